// The loop on the emulated drives with a motor near ±4π, where its reported position field wraps
// (the drive's shaft and control law go on multi-turn): the loop's measured motor position stays
// continuous across the wrap, and a turn count it cannot tell latches position_ambiguous.
#include <gtest/gtest.h>

#include <cmath>

#include "bytewrist/robstride/position_field.hpp"
#include "loop/loop_rig.hpp"

namespace bytewrist::loop {
namespace {

using testing::LoopRig;

constexpr double kNearFourPi = 12.45;  // the field ends at ±12.57 rad

// The wrist at home with motor 1 at +12.45 rad and motor 2 at -12.45 rad (their zero offsets).
config::Config offset_config() {
  config::Config config = testing::rig_config();
  config.motors[0].zero_offset = kNearFourPi;
  config.motors[1].zero_offset = -kNearFourPi;
  return config;
}

// The same, with a yaw range so wide that a motor's travel spans more than the field's period: only
// continuity tells a report's turn there.
config::Config wide_config() {
  config::Config config = offset_config();
  config.workspace.yaw_limit = 12.0;
  return config;
}

struct Crossing {
  double farthest = 0;      // the measured position farthest from zero
  double largest_step = 0;  // between two cycles
  double nearest_zero = 1e9;
};

// Cycles `cycles` times, following motor `index`'s measured position in the status.
Crossing follow(LoopRig& rig, int index, int cycles) {
  Crossing c;
  double previous = rig.snapshot().motors[index].position;
  for (int i = 0; i < cycles; ++i) {
    rig.step();
    const double position = rig.snapshot().motors[index].position;
    c.largest_step = std::max(c.largest_step, std::abs(position - previous));
    c.farthest = std::max(c.farthest, std::abs(position));
    c.nearest_zero = std::min(c.nearest_zero, std::abs(position));
    previous = position;
  }
  return c;
}

// Motor `index` is pushed `push` rad across the end of its field (the emulator moves its shaft);
// the hold command drives it back across the wrap. Its measured position stays multi-turn.
void expect_continuous_across_the_wrap(int index, double push) {
  LoopRig rig(offset_config(), {kNearFourPi, -kNearFourPi, 0.0});
  ASSERT_EQ(rig.request(control::Request::enable).verdict, control::Verdict::accepted);
  rig.run(LoopRig::kEnableCycles);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  const double start = rig.snapshot().motors[index].position;
  rig.motors.place(index, start + push, rig.now);
  const double shaft = rig.motors.motor(index).state().position;
  ASSERT_GT(std::abs(shaft), 12.57) << "the push did not take the shaft beyond the field";
  const double field = robstride::wrap_to_position_field(shaft, *robstride::find_model("RS05"));
  ASSERT_LT(std::abs(field), 12.57 - 0.05) << "the drive reports a wrapped position";
  ASSERT_LT(field * shaft, 0.0) << "the wrapped report has the other sign";

  const Crossing c = follow(rig, index, 500);  // 1 s
  const StatusRecord s = rig.snapshot();
  EXPECT_EQ(s.state, control::DaemonState::enabled) << s.fault.describe({1, 2, 3});
  EXPECT_FALSE(s.fault_latched);
  EXPECT_GT(c.farthest, 12.57) << "the measured position never went beyond the field";
  EXPECT_GT(c.nearest_zero, 12.0) << "the measured position jumped to the wrapped report";
  EXPECT_LE(c.largest_step, std::abs(push) + 0.01);
  EXPECT_NEAR(s.motors[index].position, start, 0.01) << "the hold brought it back across";
  EXPECT_NEAR(rig.motors.motor(index).state().position, start, 0.01);
}

TEST(PositionWrapLoop, KeepsAMotorsPositionContinuousAcrossPlusFourPiAndBack) {
  expect_continuous_across_the_wrap(0, +0.2);
}

TEST(PositionWrapLoop, KeepsAMotorsPositionContinuousAcrossMinusFourPiAndBack) {
  expect_continuous_across_the_wrap(1, -0.2);
}

TEST(PositionWrapLoop, LatchesPositionAmbiguousOnAJumpNoMotorCanMake) {
  config::Config config = testing::rig_config();
  config.workspace.yaw_limit = 12.0;  // motor 1's travel wider than the field's period
  LoopRig rig(config, {0.1, 0.0, 0.0});
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  rig.motors.place(0, 2.1, rig.now);  // 2 rad in a cycle; RS05 reaches 1.1 rad
  rig.run(2);
  const StatusRecord s = rig.snapshot();
  EXPECT_EQ(s.state, control::DaemonState::fault);
  EXPECT_EQ(s.fault.kind, control::FaultKind::position_ambiguous);
  EXPECT_EQ(s.fault.motor, 0);
  EXPECT_EQ(s.fault.bits, static_cast<std::uint32_t>(robstride::PositionDoubt::implausible_jump));
  EXPECT_NEAR(s.motors[0].position, 0.1, 0.01) << "the last known position is kept";
}

TEST(PositionWrapLoop, RefusesToClearAFaultOnceAMotorWasSilentLongEnoughToTurnHalfTheField) {
  // 0.3 s without a report: an RS05 at 50 rad/s could have turned half the field's period, and
  // this motor's travel spans more than a period.
  LoopRig rig(wide_config(), {kNearFourPi, -kNearFourPi, 0.0});
  rig.inject("silent 1");
  rig.run(150);
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::motor_silent);
  rig.inject("silent 1 off");
  rig.run(5);
  const RequestResult result = rig.request(control::Request::clear_fault);
  EXPECT_EQ(result.verdict, control::Verdict::refused);
  ASSERT_TRUE(result.has_cause);
  EXPECT_EQ(result.cause.kind, control::FaultKind::position_ambiguous);
  EXPECT_EQ(result.cause.motor, 0);
  EXPECT_EQ(result.cause.bits,
            static_cast<std::uint32_t>(robstride::PositionDoubt::reports_interrupted));
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::fault);
}

TEST(PositionWrapLoop, KeepsThePositionThroughAnySilenceWhereTheTravelFitsOnePeriod) {
  // The shipped yaw range: motor 1 moves within 12.45 +- 8.3 rad, less than the field's 25.1 rad
  // period, so a report names one position of it however long the silence was.
  LoopRig rig(offset_config(), {kNearFourPi, -kNearFourPi, 0.0});
  rig.inject("silent 1");
  rig.run(500);
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::motor_silent);
  rig.inject("silent 1 off");
  rig.run(100);
  const RequestResult result = rig.request(control::Request::clear_fault);
  EXPECT_EQ(result.verdict, control::Verdict::accepted) << result.cause.describe({1, 2, 3});
  EXPECT_NEAR(rig.snapshot().motors[0].position, kNearFourPi, 0.01);
}

TEST(PositionWrapLoop, ClearsAFaultAfterASilenceTooShortToLoseATurn) {
  // The silence at 0.1 s with the wide travel: the turn count is kept and the clear is accepted.
  LoopRig rig(wide_config(), {kNearFourPi, -kNearFourPi, 0.0});
  rig.inject("silent 1");
  rig.run(50);
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::motor_silent);
  rig.inject("silent 1 off");
  rig.run(100);  // the misses of the silence leave the window of the last 64 replies
  const RequestResult result = rig.request(control::Request::clear_fault);
  EXPECT_EQ(result.verdict, control::Verdict::accepted) << result.cause.describe({1, 2, 3});
}

}  // namespace
}  // namespace bytewrist::loop
