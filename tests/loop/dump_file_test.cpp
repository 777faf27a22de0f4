#include "bytewrist/loop/dump_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bytewrist/loop/flight_recorder.hpp"

namespace bytewrist::loop {
namespace {

namespace fs = std::filesystem;

class DumpFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("dump-file-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string text_of(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream all;
    all << in.rdbuf();
    return all.str();
  }
  std::vector<StatusRecord> samples(int n) const {
    std::vector<StatusRecord> out(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)].stamp = from_ns(i * 1'000'000);
    return out;
  }
  std::size_t files_in_dir() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), {}));
  }

  fs::path dir_;
};

TEST_F(DumpFileTest, WritesTheHeaderAndOneRowPerSample) {
  const fs::path path = dir_ / "dump.csv";
  ASSERT_TRUE(write_dump_file(path, samples(3)));
  const std::vector<StatusRecord> three = samples(3);
  std::string expected = FlightRecorder::csv_header();
  for (const StatusRecord& s : three) expected += FlightRecorder::csv_row(s);
  EXPECT_EQ(text_of(path), expected);
  EXPECT_EQ(files_in_dir(), 1u);  // no temporary left beside it
}

TEST_F(DumpFileTest, IsReadableByTheGroupAndWritableByNoOneElse) {
  const mode_t before = ::umask(0);  // even with no umask to narrow it
  const auto written = write_dump_file(dir_ / "dump.csv", samples(1));
  ::umask(before);
  ASSERT_TRUE(written);
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / "dump.csv").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

TEST_F(DumpFileTest, ReplacesASymlinkAtItsPathInsteadOfWritingThroughIt) {
  const fs::path victim = dir_ / "victim";
  std::ofstream(victim) << "not the recorder's\n";
  fs::create_symlink(victim, dir_ / "dump.csv");
  ASSERT_TRUE(write_dump_file(dir_ / "dump.csv", samples(2)));
  EXPECT_EQ(text_of(victim), "not the recorder's\n");
  EXPECT_FALSE(fs::is_symlink(fs::symlink_status(dir_ / "dump.csv")));
  EXPECT_EQ(text_of(dir_ / "dump.csv").rfind(FlightRecorder::csv_header(), 0), 0u);
}

TEST_F(DumpFileTest, LeavesNoTemporaryBehindWhenItCannotTakeThePath) {
  fs::create_directories(dir_ / "dump.csv" / "inside");  // a non-empty directory there
  const auto written = write_dump_file(dir_ / "dump.csv", samples(2));
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, DumpErrc::kCannotRename);
  EXPECT_NE(written.error().message().find("cannot rename"), std::string::npos);
  EXPECT_EQ(files_in_dir(), 1u);  // only the directory
}

TEST_F(DumpFileTest, SaysWhyWhenItsDirectoryDoesNotExist) {
  const auto written = write_dump_file(dir_ / "missing" / "dump.csv", samples(1));
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, DumpErrc::kCannotOpen);
  EXPECT_EQ(written.error().sys_errno, ENOENT);
  EXPECT_EQ(written.error().message(), "cannot create a temporary file beside " +
                                           (dir_ / "missing" / "dump.csv").string() +
                                           ": No such file or directory");
}

}  // namespace
}  // namespace bytewrist::loop
