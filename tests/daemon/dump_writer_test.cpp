#include "bytewrist/daemon/dump_writer.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <mutex>

namespace bytewrist::daemon {
namespace {

namespace fs = std::filesystem;

// The writer's reports, waited for (no timing: each wait ends when the report comes).
class Reports {
 public:
  void add(const DumpWriter::Outcome& outcome) {
    std::lock_guard lock(mutex_);
    seen_.push_back(outcome);
    changed_.notify_all();
  }
  DumpWriter::Outcome wait_for(std::size_t n) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return seen_.size() >= n; });
    return seen_[n - 1];
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<DumpWriter::Outcome> seen_;
};

TEST(DumpWriter, WritesEachPostedDumpOnItsThreadAndKeepsTheNewest) {
  const fs::path dir = fs::path(::testing::TempDir()) / "dump-writer";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const FaultArchive archive((dir / "rec.csv").string(), nullptr, 1);
  Reports reports;
  DumpWriter writer(
      archive, [&](const DumpWriter::Outcome& o) { reports.add(o); }, 64 * 1024);
  EXPECT_EQ(writer.last_written(), "");

  const std::string first = (dir / "rec-20261224T051203.120Z.csv").string();
  writer.post(first, std::vector<loop::StatusRecord>(3));
  const DumpWriter::Outcome one = reports.wait_for(1);
  EXPECT_FALSE(one.error);
  EXPECT_TRUE(fs::exists(first));
  EXPECT_EQ(writer.last_written(), first);

  const std::string second = (dir / "rec-20261224T051204.000Z.csv").string();
  writer.post(second, std::vector<loop::StatusRecord>(3));
  const DumpWriter::Outcome two = reports.wait_for(2);
  EXPECT_EQ(two.removed, std::vector<std::string>{first});
  EXPECT_FALSE(fs::exists(first));
  EXPECT_EQ(writer.last_written(), second);
  fs::remove_all(dir);
}

TEST(DumpWriter, ReportsADumpItCouldNotWriteAndNamesNoneWritten) {
  const FaultArchive archive("/nonexistent-dir/rec.csv", nullptr, 5);
  Reports reports;
  DumpWriter writer(
      archive, [&](const DumpWriter::Outcome& o) { reports.add(o); }, 64 * 1024);
  writer.post("/nonexistent-dir/rec-20261224T051203.120Z.csv", std::vector<loop::StatusRecord>(1));
  const DumpWriter::Outcome outcome = reports.wait_for(1);
  ASSERT_TRUE(outcome.error);
  EXPECT_EQ(outcome.error->code, loop::DumpErrc::kCannotOpen);
  EXPECT_EQ(writer.last_written(), "");
}

}  // namespace
}  // namespace bytewrist::daemon
