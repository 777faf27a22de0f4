#include "bytewrist/loop/flight_recorder.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <string>

#include "loop/loop_rig.hpp"

namespace bytewrist::loop {
namespace {

StatusRecord sample_at(std::int64_t t_ns) {
  StatusRecord s;
  s.stamp = from_ns(t_ns);
  return s;
}

TEST(FlightRecorder, KeepsTheNewestSamplesOldestFirstWhenTheRingWraps) {
  FlightRecorder recorder(4);
  for (int t = 1; t <= 6; ++t) recorder.record(sample_at(t));
  const auto samples = recorder.copy();
  ASSERT_EQ(samples.size(), 4u);
  EXPECT_EQ(to_ns(samples.front().stamp), 3);
  EXPECT_EQ(to_ns(samples.back().stamp), 6);
}

TEST(FlightRecorder, WritesNothingUntilADumpIsRequested) {
  FlightRecorder recorder(4);
  recorder.record(sample_at(1));
  const std::string path = ::testing::TempDir() + "/recorder-none.csv";
  std::remove(path.c_str());
  const auto written = recorder.dump_if_requested(path);
  ASSERT_TRUE(written);
  EXPECT_FALSE(*written);
  EXPECT_FALSE(std::ifstream(path).good());
}

TEST(FlightRecorder, WritesTheRingAsCsvWhenADumpIsRequested) {
  FlightRecorder recorder(8);
  for (int t = 1; t <= 3; ++t) recorder.record(sample_at(t * 1'000'000'000LL));
  recorder.request_dump();
  const std::string path = ::testing::TempDir() + "/recorder.csv";
  const auto written = recorder.dump_if_requested(path);
  ASSERT_TRUE(written) << written.error().message();
  EXPECT_TRUE(*written);
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header + "\n", FlightRecorder::csv_header());
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3);
}

TEST(FlightRecorder, SkipsRecordingWhileADumpIsPending) {
  FlightRecorder recorder(8);
  recorder.record(sample_at(1));
  recorder.request_dump();
  recorder.record(sample_at(2));  // frozen: the ring holds what led up to the fault
  EXPECT_EQ(recorder.size(), 1u);
}

TEST(FlightRecorder, SaysWhyWhenThePathCannotBeWritten) {
  FlightRecorder recorder(2);
  recorder.record(sample_at(1));
  recorder.request_dump();
  const auto written = recorder.dump_if_requested("/nonexistent-dir/recorder.csv");
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, DumpErrc::kCannotOpen);
  EXPECT_EQ(written.error().sys_errno, ENOENT);
  EXPECT_NE(written.error().message().find("/nonexistent-dir"), std::string::npos);
}

TEST(FlightRecorder, IsSignalledByTheLoopWhenAFaultLatches) {
  testing::LoopRig rig;
  rig.run(5);
  rig.inject("silent 1");
  rig.run(30);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::fault);
  const std::string path = ::testing::TempDir() + "/recorder-fault.csv";
  const auto written = rig.recorder.dump_if_requested(path);
  ASSERT_TRUE(written);
  EXPECT_TRUE(*written);
}

}  // namespace
}  // namespace bytewrist::loop
