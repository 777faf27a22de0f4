// The run modes' control laws on the motor model: each mode's motion, step by step (pure; time is
// step counts of 100 µs).
#include "bytewrist/emu/drive_modes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace bytewrist::emu {
namespace {

constexpr double kDt = 1e-4;        // s, PhysicsParams' default step
constexpr long kOneSecond = 10000;  // steps

ModeParams limits() {
  ModeParams p;
  p.limit_cur = 11.0;    // A: RS05's peak current
  p.torque_limit = 5.5;  // N·m
  p.limit_spd = 10.0;    // rad/s
  p.acc_rad = 20.0;      // rad/s²
  return p;
}

// A motor in `mode`, enabled at rest at 0, and its drive.
struct Rig {
  MotorPhysics motor{PhysicsParams{}};
  ModeDrive drive{PhysicsParams{}.inertia};
  ModeParams params = limits();
  double peak_speed = 0;   // the largest |velocity| seen
  double peak_torque = 0;  // the largest |torque| applied
  long steps = 0;

  explicit Rig(RunMode mode) { drive.start(mode, motor.state()); }

  // Runs `n` steps; `each` sees the state after every step.
  template <class Each>
  void run(long n, Each&& each) {
    for (long i = 0; i < n; ++i) {
      motor.advance_under(
          1, [this](const MotorState& s, double dt) { return drive.torque(params, s, dt); });
      ++steps;
      peak_speed = std::max(peak_speed, std::abs(motor.state().velocity));
      peak_torque = std::max(peak_torque, std::abs(motor.state().torque));
      each(motor.state());
    }
  }
  void run(long n) {
    run(n, [](const MotorState&) {});
  }
};

// ---- the trapezoid profile of PP -------------------------------------------------------------

TEST(TrapezoidProfile, CruisesAtTheSpeedAndChangesSpeedByAtMostTheAccelerationEachStep) {
  TrapezoidProfile profile;
  profile.reset(0.0);
  profile.move_to(3.0, 4.0, 8.0);  // 0.5 s up (1 rad), 0.25 s at 4 rad/s, 0.5 s down
  double peak = 0, last = 0;
  long steps = 0;
  while (!profile.arrived() && steps < 10 * kOneSecond) {
    profile.step(kDt);
    ++steps;
    // 1e-9: the rounding of the sums over a long move
    ASSERT_LE(std::abs(profile.velocity() - last), 8.0 * kDt * (1 + 1e-9)) << "step " << steps;
    ASSERT_LE(std::abs(profile.velocity()), 4.0) << "step " << steps;
    ASSERT_LE(profile.position(), 3.0) << "overshoot at step " << steps;
    last = profile.velocity();
    peak = std::max(peak, last);
  }
  ASSERT_TRUE(profile.arrived());
  EXPECT_EQ(profile.position(), 3.0);
  EXPECT_DOUBLE_EQ(peak, 4.0);
  EXPECT_NEAR(steps * kDt, 1.25, 0.005);
}

TEST(TrapezoidProfile, MakesATriangleOnAMoveTooShortToReachTheSpeed) {
  TrapezoidProfile profile;
  profile.reset(1.0);
  profile.move_to(0.5, 10.0, 8.0);  // 0.5 back: peak sqrt(8 · 0.5) = 2 rad/s after 0.25 s
  double peak = 0;
  long steps = 0;
  while (!profile.arrived() && steps < 10 * kOneSecond) {
    profile.step(kDt);
    ++steps;
    peak = std::max(peak, -profile.velocity());
  }
  EXPECT_EQ(profile.position(), 0.5);
  EXPECT_NEAR(peak, 2.0, 8.0 * kDt * 2);
  EXPECT_NEAR(steps * kDt, 0.5, 0.005);
}

TEST(TrapezoidProfile, StopsAtTheBrakingDistanceOnAControlledStop) {
  TrapezoidProfile profile;
  profile.reset(0.0);
  profile.move_to(10.0, 4.0, 8.0);
  for (long i = 0; i < kOneSecond; ++i) profile.step(kDt);  // cruising at 4 by now
  ASSERT_DOUBLE_EQ(profile.velocity(), 4.0);
  const double at_stop = profile.position();
  profile.stop();
  long steps = 0;
  while (!profile.arrived() && steps < 10 * kOneSecond) {
    profile.step(kDt);
    ++steps;
  }
  EXPECT_NEAR(profile.position() - at_stop, 4.0 * 4.0 / (2 * 8.0), 1e-3);  // v²/2a = 1
  EXPECT_NEAR(steps * kDt, 0.5, 0.005);
}

// ---- the modes on the motor ---------------------------------------------------------------------

TEST(DriveModes, CyclicPositionReachesLocRefWithoutExceedingLimitSpd) {
  Rig rig(RunMode::cyclic_position);
  rig.params.limit_spd = 2.0;
  rig.params.loc_ref = 1.5;
  rig.run(2 * kOneSecond);  // 1.5 rad at 2 rad/s: 0.75 s and the approach
  EXPECT_NEAR(rig.motor.state().position, 1.5, 1e-3);
  EXPECT_NEAR(rig.motor.state().velocity, 0.0, 1e-3);
  EXPECT_LE(rig.peak_speed, 2.0);
  EXPECT_GT(rig.peak_speed, 1.99);  // the limit, not the loop, set the speed
}

TEST(DriveModes, CyclicPositionFollowsANewLocRefEachStep) {
  Rig rig(RunMode::cyclic_position);
  rig.params.limit_spd = 5.0;
  double worst_lag = 0;
  for (long i = 0; i < kOneSecond; ++i) {  // a 1 rad/s ramp streamed as loc_ref
    rig.params.loc_ref = (i + 1) * kDt;
    rig.run(1);
    if (i > kOneSecond / 2)
      worst_lag = std::max(worst_lag, rig.params.loc_ref - rig.motor.state().position);
  }
  EXPECT_LT(worst_lag, 1.0 / ModeDrive::kPositionGain * 1.2);  // the position loop's lag, v/Kp
  EXPECT_NEAR(rig.motor.state().velocity, 1.0, 0.01);
}

TEST(DriveModes, VelocityReachesSpdRefAtAccRadAndNoFaster) {
  Rig rig(RunMode::velocity);
  rig.params.spd_ref = 8.0;
  rig.params.acc_rad = 20.0;  // 0.4 s of ramp
  rig.run(kOneSecond, [&rig](const MotorState& s) {
    ASSERT_LE(s.velocity, 20.0 * rig.steps * kDt) << "ahead of the ramp at step " << rig.steps;
  });
  EXPECT_NEAR(rig.motor.state().velocity, 8.0, 1e-3);
  EXPECT_LE(rig.peak_speed, 8.0);
}

TEST(DriveModes, VelocityAccelerationIsBoundedByLimitCur) {
  Rig rig(RunMode::velocity);
  rig.params.spd_ref = 20.0;
  rig.params.acc_rad = 1000.0;  // the reference jumps: the current limit sets the acceleration
  rig.params.limit_cur = 0.2;   // A: 0.1 N·m
  rig.run(kOneSecond / 10);
  EXPECT_LE(rig.peak_torque, kTorqueConstant * 0.2 + 1e-12);
  EXPECT_DOUBLE_EQ(rig.peak_torque, 0.1);
  // 0.1 N·m less friction (0.03 + 0.02·v) on 5e-4 kg·m²: below 140 rad/s² throughout.
  EXPECT_LT(rig.motor.state().velocity, 140.0 * 0.1);
  EXPECT_GT(rig.motor.state().velocity, 0.0);
}

TEST(DriveModes, VelocityReversesToANegativeSpdRef) {
  Rig rig(RunMode::velocity);
  rig.params.spd_ref = 3.0;
  rig.run(kOneSecond / 2);
  rig.params.spd_ref = -3.0;
  rig.run(kOneSecond);
  EXPECT_NEAR(rig.motor.state().velocity, -3.0, 1e-3);
}

TEST(DriveModes, CurrentModeAppliesKtTimesIqRef) {
  Rig rig(RunMode::current);
  rig.params.iq_ref = 0.2;  // A → 0.1 N·m
  rig.run(1);
  EXPECT_DOUBLE_EQ(rig.motor.state().torque, kTorqueConstant * 0.2);
  rig.run(kOneSecond);
  // At terminal speed the torque balances friction: (0.1 − 0.03) / 0.02 = 3.5 rad/s.
  EXPECT_NEAR(rig.motor.state().velocity, 3.5, 1e-3);
  EXPECT_DOUBLE_EQ(rig.motor.state().torque, 0.1);
}

TEST(DriveModes, CurrentModeIsHeldToTheTorqueLimit) {
  Rig rig(RunMode::current);
  rig.params.iq_ref = -11.0;  // 5.5 N·m asked
  rig.params.torque_limit = 1.0;
  rig.run(1);
  EXPECT_DOUBLE_EQ(rig.motor.state().torque, -1.0);
}

TEST(DriveModes, ProfilePositionFollowsItsTrapezoidToLocRef) {
  Rig rig(RunMode::profile_position);
  rig.drive.move_to(3.0, 4.0, 8.0);  // 0.5 s up, 0.25 s at 4 rad/s, 0.5 s down: 1.25 s
  double at_profile_end = 0;
  rig.run(2 * kOneSecond, [&](const MotorState& s) {
    const double lag = rig.drive.profile().position() - s.position;
    ASSERT_LT(std::abs(lag), 0.02) << "off the profile at step " << rig.steps;
    if (rig.steps == static_cast<long>(1.25 * kOneSecond)) at_profile_end = s.position;
  });
  EXPECT_NEAR(rig.motor.state().position, 3.0, 1e-3);
  EXPECT_LE(rig.peak_speed, 4.0);
  EXPECT_GT(rig.peak_speed, 3.99);
  EXPECT_NEAR(at_profile_end, 3.0, 0.01);  // it arrives when its profile does, not before
}

TEST(DriveModes, OperationModeHasNoTorqueHere) {
  Rig rig(RunMode::operation);  // operation control is the physics' own law, not a mode drive
  rig.params.iq_ref = 5.0;
  rig.run(10);
  EXPECT_EQ(rig.peak_torque, 0.0);
}

}  // namespace
}  // namespace bytewrist::emu
