#include "bytewrist/daemon/fault_archive.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace bytewrist::daemon {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using std::chrono::system_clock;

// 2026-12-24 05:12:03.120 UTC
const system_clock::time_point kWhen = system_clock::time_point(milliseconds(1798089123120LL));

class FaultArchiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::path(::testing::TempDir()) /
        ("archive-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void touch(const std::string& name) const { std::ofstream(dir_ / name) << "x\n"; }

  fs::path dir_;
};

TEST_F(FaultArchiveTest, NamesEachDumpForItsUtcTimeBesideTheConfiguredPath) {
  const FaultArchive archive((dir_ / "flight-recorder.csv").string(), nullptr, 20);
  EXPECT_EQ(archive.next_path(kWhen), (dir_ / "flight-recorder-20261224T051203.120Z.csv").string());
}

TEST_F(FaultArchiveTest, PutsARelativePathInTheStateDirectory) {
  const FaultArchive archive("flight-recorder.csv", dir_.c_str(), 20);
  EXPECT_EQ(archive.base(), (dir_ / "flight-recorder.csv").string());
  const FaultArchive absolute("/var/lib/elsewhere/rec.csv", dir_.c_str(), 20);
  EXPECT_EQ(absolute.base(), "/var/lib/elsewhere/rec.csv");
  const FaultArchive by_hand("rec.csv", nullptr, 20);
  EXPECT_EQ(by_hand.next_path(kWhen), "./rec-20261224T051203.120Z.csv");
}

TEST_F(FaultArchiveTest, NeverNamesAFileThatIsThere) {
  const FaultArchive archive((dir_ / "rec.csv").string(), nullptr, 20);
  touch("rec-20261224T051203.120Z.csv");
  EXPECT_EQ(archive.next_path(kWhen), (dir_ / "rec-20261224T051203.121Z.csv").string());
}

TEST_F(FaultArchiveTest, KeepsTheNewestDumpsAndNothingElseIsTouched) {
  const FaultArchive archive((dir_ / "rec.csv").string(), nullptr, 2);
  for (const char* name : {"rec-20261224T051203.120Z.csv", "rec-20250101T000000.000Z.csv",
                           "rec-20261231T235959.999Z.csv", "rec.csv", "rec-notes.csv",
                           "other-20200101T000000.000Z.csv"}) {
    touch(name);
  }
  EXPECT_EQ(archive.dumps().size(), 3u);
  const std::vector<std::string> removed = archive.prune();
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0], (dir_ / "rec-20250101T000000.000Z.csv").string());
  const std::vector<std::string> left = archive.dumps();
  ASSERT_EQ(left.size(), 2u);
  EXPECT_EQ(left[0], (dir_ / "rec-20261224T051203.120Z.csv").string());
  for (const char* kept : {"rec.csv", "rec-notes.csv", "other-20200101T000000.000Z.csv"}) {
    EXPECT_TRUE(fs::exists(dir_ / kept)) << kept;
  }
}

}  // namespace
}  // namespace bytewrist::daemon
