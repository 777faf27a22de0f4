#include "bytewrist/control/shaping.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace bytewrist::control {
namespace {

kinematics::Workspace make_workspace() {
  return *kinematics::Workspace::create(0.7, 0.02);
}

TEST(ClampSetpoint, LeavesASetpointInsideTheWorkspaceUnchanged) {
  const auto out = clamp_setpoint(make_workspace(), Eigen::Vector3d(0.1, -0.2, 1.0));
  ASSERT_TRUE(out);
  EXPECT_FALSE(out->clamped);
  EXPECT_EQ(out->rpy, Eigen::Vector3d(0.1, -0.2, 1.0));
}

TEST(ClampSetpoint, ClampsASetpointOutsideTheWorkspaceOntoTheLimit) {
  const auto out = clamp_setpoint(make_workspace(), Eigen::Vector3d(0.9, 0.0, 0.5));
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->clamped);
  EXPECT_NEAR(out->rpy[0], 0.68, 1e-12);
  EXPECT_DOUBLE_EQ(out->rpy[1], 0.0);
  EXPECT_DOUBLE_EQ(out->rpy[2], 0.5);
}

TEST(ClampSetpoint, ClampsAHugeFiniteSetpointInsideTheLimit) {
  const auto out = clamp_setpoint(make_workspace(), Eigen::Vector3d(1e300, -1e300, 0.0));
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->clamped);
  EXPECT_TRUE(out->rpy.allFinite());
  EXPECT_LT(std::hypot(out->rpy[0], out->rpy[1]), 0.7);
}

TEST(ClampSetpoint, RefusesANaNAndNamesTheAxis) {
  const auto out = clamp_setpoint(make_workspace(), Eigen::Vector3d(0.0, std::nan(""), 0.0));
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().axis, 1);
  EXPECT_NE(out.error().message().find("pitch"), std::string::npos);
}

TEST(ClampSetpoint, RefusesAnInfinity) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(clamp_setpoint(make_workspace(), Eigen::Vector3d(0.0, 0.0, -inf)));
}

constexpr ShapingLimits kLimits{3.0, 40.0};
constexpr double kDt = 0.002;

TEST(SetpointShaper, StartsAtRestWhereItIsReset) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(shaper.pose(), Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_TRUE(shaper.at_rest());
}

TEST(SetpointShaper, NeverExceedsTheRateLimit) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  for (int i = 0; i < 2000; ++i) {
    shaper.step(Eigen::Vector3d(0.5, -0.4, 3.0), kDt);
    ASSERT_LE(shaper.rate().norm(), kLimits.max_velocity + 1e-12) << "step " << i;
  }
}

TEST(SetpointShaper, NeverExceedsTheAccelerationLimit) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  Eigen::Vector3d previous_rate = shaper.rate();
  for (int i = 0; i < 2000; ++i) {
    // A target that jumps around: the limiter must still respect the acceleration bound.
    const Eigen::Vector3d target =
        (i / 100) % 2 ? Eigen::Vector3d(0.5, 0.3, -1.0) : Eigen::Vector3d(-0.4, 0.1, 2.0);
    shaper.step(target, kDt);
    ASSERT_LE((shaper.rate() - previous_rate).norm() / kDt, kLimits.max_acceleration * (1 + 1e-9))
        << "step " << i;
    previous_rate = shaper.rate();
  }
}

TEST(SetpointShaper, ReachesTheTargetAndComesToRest) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  const Eigen::Vector3d target(0.3, -0.2, 1.5);
  for (int i = 0; i < 1000; ++i) shaper.step(target, kDt);
  EXPECT_LT((shaper.pose() - target).norm(), 1e-12);
  EXPECT_TRUE(shaper.at_rest());
}

TEST(SetpointShaper, MovesAllAxesAlongTheStraightLineToTheTarget) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  const Eigen::Vector3d target(0.4, 0.2, -0.4);
  for (int i = 0; i < 50; ++i) {
    shaper.step(target, kDt);
    const Eigen::Vector3d along = target.normalized() * shaper.pose().dot(target.normalized());
    ASSERT_LT((shaper.pose() - along).norm(), 1e-12);
  }
}

TEST(SetpointShaper, GoesTheShortWayRoundInYaw) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d(0.0, 0.0, 3.0));
  for (int i = 0; i < 1000; ++i) shaper.step(Eigen::Vector3d(0.0, 0.0, -3.0), kDt);
  // -3 is 2pi - 6 = 0.283 rad ahead of +3, so the yaw ends at 2pi - 3, multi-turn.
  EXPECT_NEAR(shaper.pose()[2], 2.0 * std::numbers::pi - 3.0, 1e-12);
}

TEST(SetpointShaper, IgnoresANonPositiveTimeStep) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  shaper.step(Eigen::Vector3d(0.5, 0.0, 0.0), 0.0);
  shaper.step(Eigen::Vector3d(0.5, 0.0, 0.0), -1.0);
  EXPECT_EQ(shaper.pose(), Eigen::Vector3d::Zero());
}

TEST(SetpointShaper, IgnoresANonFiniteTarget) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  shaper.step(Eigen::Vector3d(std::nan(""), 0.0, 0.0), kDt);
  EXPECT_EQ(shaper.pose(), Eigen::Vector3d::Zero());
}

TEST(SetpointShaper, BrakesToAStopWhenTheTargetIsItsOwnPoseWhileMoving) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  for (int i = 0; i < 100; ++i) shaper.step(Eigen::Vector3d(0.0, 0.0, 5.0), kDt);
  ASSERT_GT(shaper.rate().norm(), 1.0);
  for (int i = 0; i < 1000; ++i) {
    shaper.step(shaper.pose(), kDt);
    ASSERT_TRUE(shaper.pose().allFinite());
  }
  EXPECT_TRUE(shaper.at_rest());
}

TEST(SetpointShaper, StoppingPoseIsWhereBrakingComesToRest) {
  SetpointShaper shaper(kLimits);
  shaper.reset(Eigen::Vector3d::Zero());
  for (int i = 0; i < 100; ++i) shaper.step(Eigen::Vector3d(0.0, 0.0, 2.5), kDt);
  const Eigen::Vector3d stop = shaper.stopping_pose();
  EXPECT_GT(stop[2], shaper.pose()[2]);
  for (int i = 0; i < 2000; ++i) shaper.step(stop, kDt);
  EXPECT_TRUE(shaper.at_rest());
  EXPECT_NEAR(shaper.pose()[2], stop[2], 1e-12);
}

// A moving target (a trajectory) within the limits is followed exactly, with its rate.
TEST(SetpointShaper, FollowsAMovingTargetWithinTheLimitsExactly) {
  SetpointShaper shaper({3.0, 40.0});
  const double dt = 0.002, w = 4.0, r = 0.5;  // speed 2 rad/s, acceleration 8 rad/s^2
  const auto reference = [&](double t) {
    return Eigen::Vector3d(r * std::cos(w * t), r * std::sin(w * t), 0.1 * t);
  };
  const auto rate = [&](double t) {
    return Eigen::Vector3d(-r * w * std::sin(w * t), r * w * std::cos(w * t), 0.1);
  };
  shaper.reset(reference(0.0));
  int on_it = -1;
  for (int k = 1; k <= 2000; ++k) {
    const double t = k * dt;
    shaper.step(reference(t), rate(t), dt);
    if (on_it < 0 && !shaper.lagging()) on_it = k;  // from rest it first has to catch up
    if (on_it > 0) {
      ASSERT_LT((shaper.pose() - reference(t)).norm(), 1e-12) << "step " << k;
      EXPECT_EQ(shaper.rate(), rate(t));
      EXPECT_FALSE(shaper.lagging());
    }
  }
  EXPECT_GT(on_it, 0);
  EXPECT_LT(on_it, 100);
}

// One faster than the limits is chased at the limits, and the shaper says it lags.
TEST(SetpointShaper, LagsAMovingTargetFasterThanTheRateLimitWithinTheLimits) {
  SetpointShaper shaper({3.0, 40.0});
  const double dt = 0.002;
  shaper.reset(Eigen::Vector3d::Zero());
  Eigen::Vector3d previous_rate = Eigen::Vector3d::Zero();
  for (int k = 1; k <= 500; ++k) {
    const double t = k * dt;
    shaper.step(Eigen::Vector3d(6.0 * t, 0.0, 0.0), Eigen::Vector3d(6.0, 0.0, 0.0), dt);
    EXPECT_LE(shaper.rate().norm(), 3.0 + 1e-12);
    EXPECT_LE((shaper.rate() - previous_rate).norm(), 40.0 * dt + 1e-12);
    previous_rate = shaper.rate();
    EXPECT_TRUE(shaper.lagging()) << "step " << k;
  }
  EXPECT_LT(shaper.pose()[0], 3.0 * 1.0);
}

// Behind a target that then moves within the limits, it catches up and follows it exactly,
// passing it by no more than the last step's braking (a·dt^2) on the way.
TEST(SetpointShaper, CatchesUpWithAMovingTargetWithoutPassingIt) {
  SetpointShaper shaper({3.0, 40.0});
  const double dt = 0.002;
  shaper.reset(Eigen::Vector3d::Zero());
  int caught = -1;
  for (int k = 1; k <= 1000; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d reference(0.3 + 1.0 * t, 0.0, 0.0);
    shaper.step(reference, Eigen::Vector3d(1.0, 0.0, 0.0), dt);
    EXPECT_LE(shaper.pose()[0], reference[0] + 40.0 * dt * dt) << "step " << k;
    if (caught < 0 && !shaper.lagging()) caught = k;
    if (caught >= 0) {
      EXPECT_LT(std::abs(shaper.pose()[0] - reference[0]), 1e-12);
    }
  }
  EXPECT_GT(caught, 0);
}

kinematics::Workspace yaw_limited() {
  return *kinematics::Workspace::create(0.7, 0.02, 2.0 * std::numbers::pi);
}

TEST(ClampSetpointFrom, TurnsTheShortWayFromTheCurrentYaw) {
  const auto out = clamp_setpoint_from(yaw_limited(), Eigen::Vector3d(0.1, 0.0, -3.0), 3.0);
  ASSERT_TRUE(out);
  EXPECT_NEAR(out->rpy[2], 2.0 * std::numbers::pi - 3.0, 1e-12);
  EXPECT_FALSE(out->clamped);
}

TEST(ClampSetpointFrom, StopsAClientThatKeepsTurningAtTheYawLimitAndSaysSo) {
  // At 6.2 rad, a yaw of 0.2 is 0.366 rad further on: beyond one turn, so the wrist stops at it.
  const auto out = clamp_setpoint_from(yaw_limited(), Eigen::Vector3d(0.0, 0.0, 0.2), 6.2);
  ASSERT_TRUE(out);
  EXPECT_DOUBLE_EQ(out->rpy[2], 2.0 * std::numbers::pi);
  EXPECT_TRUE(out->clamped);
}

TEST(SetpointShaper, NeverTurnsBeyondTheYawLimitGoingTheShortWay) {
  SetpointShaper shaper({3.0, 40.0, 2.0 * std::numbers::pi});
  shaper.reset(Eigen::Vector3d(0.0, 0.0, 6.1));
  for (int k = 0; k < 1000; ++k) {
    shaper.step(Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d(0.0, 0.0, 0.5), 0.002);
    EXPECT_LE(shaper.pose()[2], 2.0 * std::numbers::pi + 40.0 * 0.002 * 0.002);
  }
  EXPECT_NEAR(shaper.pose()[2], 2.0 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(shaper.rate()[2], 0.0, 1e-9);
}

// The limits held on what leaves the shaper, its pose, not on its own rate: the pose's first
// difference over dt is its speed, the change of that from step to step over dt its acceleration.
// At the shipped limits (6 rad/s, 60 rad/s^2), for targets that jump and targets that move.
constexpr ShapingLimits kShipped{6.0, 60.0};

struct PoseDifferences {
  explicit PoseDifferences(const Eigen::Vector3d& start) : previous(start) {}
  // The next shaped pose, dt after the previous one.
  void add(const Eigen::Vector3d& pose, double dt) {
    const Eigen::Vector3d speed = (pose - previous) / dt;
    max_speed = std::max(max_speed, speed.norm());
    if (steps > 0) max_acceleration = std::max(max_acceleration, (speed - last_speed).norm() / dt);
    last_speed = speed;
    previous = pose;
    ++steps;
  }
  void expect_within(const ShapingLimits& limits) const {
    EXPECT_LE(max_speed, limits.max_velocity * (1 + 1e-9));
    EXPECT_LE(max_acceleration, limits.max_acceleration * (1 + 1e-9));
  }
  Eigen::Vector3d previous;
  // From rest: the pose stood still before its first step.
  Eigen::Vector3d last_speed = Eigen::Vector3d::Zero();
  double max_speed = 0, max_acceleration = 0;
  int steps = 0;
};

// A deterministic sequence of pseudo-random numbers in [-1, 1) (the same every run).
struct Sequence {
  double next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / static_cast<double>(1ULL << 52) - 1.0;
  }
  std::uint64_t state = 12345;
};

TEST(ShapedPose, StaysWithinTheLimitsForTargetsThatJump) {
  SetpointShaper shaper(kShipped);
  shaper.reset(Eigen::Vector3d::Zero());
  PoseDifferences d(shaper.pose());
  Sequence random;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  for (int k = 0; k < 50000; ++k) {
    // A new target after 1 to 256 steps: far jumps, tiny ones, and yaw across +-pi.
    if (k % (1 + static_cast<int>(128 * (1 + random.next()))) == 0) {
      const double scale = random.next() > 0 ? 0.7 : 0.002;
      target = Eigen::Vector3d(scale * random.next(), scale * random.next(), 4.0 * random.next());
    }
    d.add(shaper.step(target, kDt), kDt);
  }
  d.expect_within(kShipped);
  EXPECT_GT(d.max_speed, 0.99 * kShipped.max_velocity);  // the limits were reached, not avoided
  EXPECT_GT(d.max_acceleration, 0.99 * kShipped.max_acceleration);
}

TEST(ShapedPose, StaysWithinTheLimitsForTargetsThatMoveAndJumpWhileMoving) {
  SetpointShaper shaper(kShipped);
  Sequence random;
  PoseDifferences d(Eigen::Vector3d::Zero());
  shaper.reset(Eigen::Vector3d::Zero());
  // Circles of every speed up to twice the limit, each started at a random phase (a new
  // trajectory jumps), with the target's rate, also one that does not match its motion.
  double t = 0, phase = 0, w = 1, r = 0.3, drift = 0;
  for (int k = 0; k < 50000; ++k) {
    if (k % 400 == 0) {
      phase = 3.0 * random.next();
      w = 1.0 + 19.0 * (0.5 + 0.5 * random.next());  // speed r·w: 0.3 to 6 rad/s and beyond
      r = 0.15 + 0.45 * (0.5 + 0.5 * random.next());
      drift = random.next() > 0.5 ? 0.2 * random.next() : 0.0;  // a rate that is not its own
    }
    t += kDt;
    const double a = phase + w * t;
    const Eigen::Vector3d target(r * std::cos(a), r * std::sin(a), 0.5 * std::sin(0.5 * a));
    const Eigen::Vector3d rate(-r * w * std::sin(a) + drift, r * w * std::cos(a),
                               0.25 * w * std::cos(0.5 * a));
    d.add(shaper.step(target, rate, kDt), kDt);
  }
  d.expect_within(kShipped);
  EXPECT_GT(d.max_speed, 0.99 * kShipped.max_velocity);
}

// Following exactly, then a target that stops dead: the follow branch must not turn the stop
// into a pose jump (its velocity change is bounded by the acceleration limit too).
TEST(ShapedPose, StaysWithinTheLimitsWhenAFollowedTargetStopsOrStarts) {
  for (const double speed : {0.05, 0.5, 2.0, 5.9}) {
    SetpointShaper shaper(kShipped);
    shaper.reset(Eigen::Vector3d::Zero());
    PoseDifferences d(shaper.pose());
    double x = 0;
    for (int k = 0; k < 3000; ++k) {
      const bool moving = (k / 500) % 2 == 1;  // rests, moves, rests, ...
      if (moving) x += speed * kDt;
      d.add(shaper.step(Eigen::Vector3d(x, 0.0, 0.0),
                        Eigen::Vector3d(moving ? speed : 0.0, 0.0, 0.0), kDt),
            kDt);
    }
    SCOPED_TRACE(speed);
    d.expect_within(kShipped);
  }
}

}  // namespace
}  // namespace bytewrist::control
