#include "bytewrist/loop/flight_recorder.hpp"

#include <gtest/gtest.h>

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

TEST(FlightRecorder, GivesNothingUntilADumpIsRequested) {
  FlightRecorder recorder(4);
  recorder.record(sample_at(1));
  EXPECT_FALSE(recorder.take_dump());
}

TEST(FlightRecorder, GivesTheRingOnceWhenADumpIsRequestedAndRecordsAgainAfter) {
  FlightRecorder recorder(8);
  for (int t = 1; t <= 3; ++t) recorder.record(sample_at(t));
  recorder.request_dump();
  const auto samples = recorder.take_dump();
  ASSERT_TRUE(samples);
  ASSERT_EQ(samples->size(), 3u);
  EXPECT_EQ(to_ns(samples->back().stamp), 3);
  EXPECT_FALSE(recorder.take_dump());
  recorder.record(sample_at(4));
  EXPECT_EQ(recorder.size(), 4u);
}

TEST(FlightRecorder, SkipsRecordingWhileADumpIsPending) {
  FlightRecorder recorder(8);
  recorder.record(sample_at(1));
  recorder.request_dump();
  recorder.record(sample_at(2));  // frozen: the ring holds what led up to the fault
  EXPECT_EQ(recorder.size(), 1u);
}

TEST(FlightRecorder, EndsItsDumpWithTheCycleThatLatchedTheFault) {
  testing::LoopRig rig;
  rig.run(5);
  rig.inject("silent 1");
  rig.run(30);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::fault);
  const auto samples = rig.recorder.take_dump();
  ASSERT_TRUE(samples);
  ASSERT_GE(samples->size(), 2u);
  EXPECT_TRUE(samples->back().fault_latched);
  EXPECT_EQ(samples->back().fault.kind, control::FaultKind::motor_silent);
  EXPECT_FALSE((*samples)[samples->size() - 2].fault_latched);
}

}  // namespace
}  // namespace bytewrist::loop
