#include "bytewrist/control/temperature_watch.hpp"

#include <gtest/gtest.h>

namespace bytewrist::control {
namespace {

using std::chrono::milliseconds;

class TemperatureWatchTest : public ::testing::Test {
 protected:
  TemperatureWatchTest() {
    for (auto& m : motors) m.seen = true;
    limits.warning = 80.0;
    limits.fault = 100.0;
  }
  // One cycle in which every motor answered, motor `motor` at `celsius`.
  std::optional<FaultReason> reply(int motor, double celsius) {
    now += milliseconds(2);
    for (auto& m : motors) m.last_feedback = now;
    motors[motor].temperature = celsius;
    watch.observe(motors, limits);
    return watch.overheated(motors, limits, now);
  }
  MonotonicTime now = MonotonicTime{} + std::chrono::seconds(1);
  MotorObservations motors{};
  TemperatureLimits limits;
  TemperatureWatch watch;
};

TEST_F(TemperatureWatchTest, LatchesOnTheThirdReplyInARowAtTheFaultThreshold) {
  EXPECT_FALSE(reply(1, 100.0));
  EXPECT_FALSE(reply(1, 100.0));
  const auto fault = reply(1, 100.5);
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::motor_overheated);
  EXPECT_EQ(fault->motor, 1);
  EXPECT_EQ(fault->at, now);
  EXPECT_EQ(fault->describe({1, 2, 3}),
            "motor_overheated: motor 2 (id 2) at 100.5 °C, at or above limits.temperature_fault "
            "100 °C: let it cool below it (less load or duty, more airflow), then clear_fault");
}

TEST_F(TemperatureWatchTest, ARunOfHotRepliesOneShortOfThreeNeverLatches) {
  for (int round = 0; round < 50; ++round) {
    for (int k = 0; k < kHotReplies - 1; ++k) EXPECT_FALSE(reply(2, 140.0)) << round;
    EXPECT_FALSE(reply(2, 99.9)) << round;  // a reply below it starts the count again
  }
}

TEST_F(TemperatureWatchTest, BelowTheFaultThresholdNeverLatches) {
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(reply(0, 99.9)) << i;
}

TEST_F(TemperatureWatchTest, AReadingCountsOnceUntilANewReplyComes) {
  EXPECT_FALSE(reply(1, 101.0));
  for (int i = 0; i < 10; ++i) {  // the same reply, seen again every cycle
    watch.observe(motors, limits);
    EXPECT_FALSE(watch.overheated(motors, limits, now)) << i;
  }
  EXPECT_FALSE(reply(1, 101.0));
  EXPECT_TRUE(reply(1, 101.0));
}

TEST_F(TemperatureWatchTest, AMotorNeverHeardIsNotJudged) {
  motors[0].seen = false;
  motors[0].temperature = 500.0;
  for (int i = 0; i < 10; ++i) {
    now += milliseconds(2);
    motors[0].last_feedback = now;
    watch.observe(motors, limits);
    EXPECT_FALSE(watch.overheated(motors, limits, now)) << i;
  }
  EXPECT_FALSE(check_hot(motors, limits.fault, now));
}

TEST_F(TemperatureWatchTest, TheWarningRisesAtItsThresholdAndFallsOnlyFiveDegreesBelowIt) {
  reply(2, 79.9);
  EXPECT_FALSE(watch.warning(2));
  reply(2, 80.0);
  EXPECT_TRUE(watch.warning(2));
  EXPECT_FALSE(watch.warning(0));
  EXPECT_FALSE(watch.warning(1));
  reply(2, 75.0);  // within the hysteresis
  EXPECT_TRUE(watch.warning(2));
  reply(2, 74.9);
  EXPECT_FALSE(watch.warning(2));
  reply(2, 79.0);  // rising again: not yet at the threshold
  EXPECT_FALSE(watch.warning(2));
}

TEST_F(TemperatureWatchTest, CheckHotNamesTheFirstMotorAtOrAboveTheThresholdNow) {
  EXPECT_FALSE(check_hot(motors, 100.0, now));
  motors[2].temperature = 100.0;
  motors[1].temperature = 120.0;
  const auto hot = check_hot(motors, 100.0, now);
  ASSERT_TRUE(hot);
  EXPECT_EQ(hot->motor, 1);
  EXPECT_DOUBLE_EQ(overheat_temperature(hot->bits), 120.0);
  EXPECT_DOUBLE_EQ(overheat_threshold(hot->bits), 100.0);
}

TEST_F(TemperatureWatchTest, TheBitsCarryTheTemperatureAndTheThresholdToTheTenth) {
  const std::uint32_t bits = overheat_bits(101.46, 99.5);
  EXPECT_DOUBLE_EQ(overheat_temperature(bits), 101.5);
  EXPECT_DOUBLE_EQ(overheat_threshold(bits), 99.5);
  EXPECT_DOUBLE_EQ(overheat_temperature(overheat_bits(1e9, 100.0)), 6553.5);  // the wire's most
  EXPECT_DOUBLE_EQ(overheat_temperature(overheat_bits(-3.0, 100.0)), 0.0);
}

}  // namespace
}  // namespace bytewrist::control
