// The loop following trajectories: at the point at its time (one period ahead), replacement
// from a new trajectory's first point on, a setpoint ending it, none kept outside enabled.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include "bytewrist/loop/control_loop.hpp"
#include "loop/loop_rig.hpp"

namespace bytewrist::loop {
namespace {

using testing::LoopRig;

// A plan built and submitted as the daemon's socket thread does.
void submit(LoopRig& rig, const std::vector<TimedPose>& points, double t0) {
  control::Trajectory* plan = rig.channels.trajectories.acquire();
  ASSERT_NE(plan, nullptr);
  ASSERT_TRUE(
      plan->build(points, t0, rig.controller.workspace(), rig.channels.setpoints.written()));
  rig.channels.trajectories.submit(plan);
}

std::vector<TimedPose> line(double from, double to, double seconds) {
  std::vector<TimedPose> points;
  for (int i = 0; i <= 10; ++i) {
    const double f = i / 10.0;
    points.push_back({f * seconds, {from + f * (to - from), 0.0, 0.0}});
  }
  return points;
}

void enable(LoopRig& rig) {
  ASSERT_EQ(rig.request(control::Request::enable).verdict, control::Verdict::accepted);
  rig.run(LoopRig::kEnableCycles);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::enabled);
}

TEST(TrajectoryLoop, CommandsEachCycleThePointOnePeriodAhead) {
  LoopRig rig;
  enable(rig);
  const double t0 = to_seconds(rig.now) + 0.1;
  submit(rig, line(0.0, 0.2, 1.0), t0);  // 0.2 rad/s
  rig.run(300);                          // 0.6 s: well inside the line
  const StatusRecord s = rig.snapshot();
  const double now = to_seconds(rig.now);
  const double period = 0.002;
  EXPECT_NEAR(s.rpy_cmd[0], 0.2 * (now + period - t0), 1e-9);
  EXPECT_NEAR(s.rpy_target[0], 0.2 * (now - t0), 1e-9);  // the reference at the cycle's time
  EXPECT_TRUE(s.trajectory.present);
  EXPECT_TRUE(s.trajectory.started);
  EXPECT_FALSE(s.trajectory.lagging);
  EXPECT_EQ(s.trajectory.points, 11u);
  EXPECT_DOUBLE_EQ(s.trajectory.t0, t0);
  EXPECT_DOUBLE_EQ(s.trajectory.t_end, t0 + 1.0);
  EXPECT_FALSE(s.setpoint_stale);
}

TEST(TrajectoryLoop, HoldsBeforeTheStartAndTheLastPointAfterTheEnd) {
  LoopRig rig;
  enable(rig);
  const double t0 = to_seconds(rig.now) + 0.5;
  submit(rig, line(0.1, 0.2, 0.2), t0);
  rig.run(100);  // 0.2 s: not started
  EXPECT_NEAR(rig.snapshot().rpy_cmd[0], 0.0, 1e-12);
  EXPECT_TRUE(rig.snapshot().trajectory.present);
  EXPECT_FALSE(rig.snapshot().trajectory.started);
  rig.run(500);  // 1 s more: ended
  EXPECT_NEAR(rig.snapshot().rpy_cmd[0], 0.2, 1e-9);
  EXPECT_NEAR(rig.snapshot().rpy_meas[0], 0.2, 2e-3);
}

TEST(TrajectoryLoop, ANewTrajectoryTakesOverAtItsFirstPointWithoutAJump) {
  LoopRig rig;
  enable(rig);
  const double t0 = to_seconds(rig.now) + 0.05;
  submit(rig, line(0.0, 0.4, 2.0), t0);  // 0.2 rad/s
  rig.run(100);
  // The second goes the other way from 0.5 s after the first's t0 on.
  std::vector<TimedPose> back;
  for (int i = 0; i <= 10; ++i) back.push_back({0.5 + 0.1 * i, {0.1 - 0.02 * i, 0.0, 0.0}});
  submit(rig, back, t0);
  double previous = rig.snapshot().rpy_cmd[0], previous_rate = 0.2;
  double takeover = -1.0;
  for (int k = 0; k < 400; ++k) {
    rig.step();
    const double cmd = rig.snapshot().rpy_cmd[0];
    const double rate = (cmd - previous) / 0.002;
    EXPECT_LT(std::abs(rate - previous_rate), 40.0 * 0.002 + 0.05) << "cycle " << k;
    if (takeover < 0 && rate < 0.0) takeover = to_seconds(rig.now) - t0;
    previous = cmd;
    previous_rate = rate;
  }
  // Still the first at 0.5 s - one period; the second's from then on.
  EXPECT_GT(takeover, 0.49);
  EXPECT_LT(takeover, 0.55);
  rig.run(400);
  EXPECT_NEAR(rig.snapshot().rpy_cmd[0], -0.1, 1e-6);
}

TEST(TrajectoryLoop, ASetpointEndsTheTrajectory) {
  LoopRig rig;
  enable(rig);
  submit(rig, line(0.0, 0.3, 1.0), to_seconds(rig.now));
  rig.run(100);
  rig.channels.setpoints.write({-0.1, 0.0, 0.0}, rig.now);
  rig.run(400);
  EXPECT_FALSE(rig.snapshot().trajectory.present);
  EXPECT_NEAR(rig.snapshot().rpy_cmd[0], -0.1, 1e-9);
}

TEST(TrajectoryLoop, ATrajectorySentAfterASetpointIsFollowed) {
  LoopRig rig;
  enable(rig);
  rig.channels.setpoints.write({-0.1, 0.0, 0.0}, rig.now);
  rig.run(10);
  submit(rig, line(0.1, 0.1, 0.2), to_seconds(rig.now));
  rig.run(400);
  EXPECT_TRUE(rig.snapshot().trajectory.present);
  EXPECT_NEAR(rig.snapshot().rpy_cmd[0], 0.1, 1e-9);
}

TEST(TrajectoryLoop, FollowsNoneWhileNotEnabledAndGivesEveryPlanBack) {
  LoopRig rig;
  submit(rig, line(0.0, 0.3, 0.5), to_seconds(rig.now));
  rig.run(10);
  EXPECT_FALSE(rig.snapshot().trajectory.present);
  enable(rig);
  submit(rig, line(0.0, 0.3, 5.0), to_seconds(rig.now));
  rig.run(10);
  EXPECT_TRUE(rig.snapshot().trajectory.present);
  rig.request(control::Request::disable);
  rig.run(10);
  EXPECT_FALSE(rig.snapshot().trajectory.present);
  // Every plan is free again.
  std::vector<control::Trajectory*> plans;
  for (std::size_t i = 0; i < TrajectoryExchange::kPlans; ++i) {
    plans.push_back(rig.channels.trajectories.acquire());
    ASSERT_NE(plans.back(), nullptr) << "plan " << i;
    rig.channels.trajectories.submit(plans.back());  // taken and given back by the next cycle
  }
}

TEST(TrajectoryLoop, SaysItLagsATrajectoryFasterThanTheRateLimit) {
  LoopRig rig;
  enable(rig);
  // At rest for 0.1 s (the take-over has nothing to blend), then 8 rad/s in yaw: over
  // max_velocity, reached faster than max_acceleration allows.
  std::vector<TimedPose> points;
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.1 * i;
    points.push_back({t, {0.0, 0.0, std::clamp(8.0 * (t - 0.1), 0.0, 6.0)}});
  }
  submit(rig, points, to_seconds(rig.now));
  rig.run(300);
  EXPECT_TRUE(rig.snapshot().trajectory.lagging);
  rig.run(1000);
  EXPECT_FALSE(rig.snapshot().trajectory.lagging);
  EXPECT_NEAR(rig.snapshot().rpy_cmd[2], 6.0, 1e-9);
}

// A policy's chunks: 1 s at 50 Hz, planned every 0.5 s from an observation 20-40 ms old when they
// arrive (their start already past). The reference followed is continuous through every join.
TEST(TrajectoryLoop, FollowsLateOverlappingChunksAsOneContinuousMotion) {
  LoopRig rig;
  enable(rig);
  const double start = to_seconds(rig.now);
  const auto figure = [](double t) {
    return std::array<double, 3>{0.35 * std::sin(3.1 * t), 0.25 * std::sin(6.2 * t), 0.1 * t};
  };
  std::optional<std::array<double, 3>> previous;
  double largest_step = 0.0;
  for (int cycle = 0; cycle < 2500; ++cycle) {
    const double now = to_seconds(rig.now);
    if (cycle % 250 == 0) {
      const double observed = now - 0.02 - 0.01 * (cycle % 500 == 0);
      std::vector<TimedPose> chunk;
      for (int k = 0; k <= 50; ++k)
        chunk.push_back({k / 50.0, figure(observed - start + k / 50.0)});
      submit(rig, chunk, observed);
    }
    rig.step();
    const StatusRecord s = rig.snapshot();
    if (!s.trajectory.started) continue;
    if (previous) {
      for (int i = 0; i < 3; ++i) {
        largest_step = std::max(largest_step, std::abs(s.rpy_target[i] - (*previous)[i]));
      }
    }
    previous = s.rpy_target;
  }
  // The figure moves at most 1.6 rad/s, 3.2 mrad a cycle (a join, over 10 ms or more, a little
  // faster); a take-over that jumped would move by what two chunks disagree on: 30 ms of figure.
  EXPECT_LT(largest_step, 0.006);
}

}  // namespace
}  // namespace bytewrist::loop
