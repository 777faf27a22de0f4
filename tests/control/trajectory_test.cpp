// control::Trajectory: the spline through the points, the take-over join, the clamp and the hold.
#include "bytewrist/control/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace bytewrist::control {
namespace {

constexpr double kT0 = 1000.0;  // s on the monotonic clock

kinematics::Workspace workspace() {
  return *kinematics::Workspace::create(0.7, 0.02);
}

// A cubic per axis, small enough to stay inside the workspace over t in [0, 2].
Eigen::Vector3d cubic(double t) {
  return {0.1 + 0.2 * t - 0.15 * t * t + 0.03 * t * t * t, -0.2 + 0.05 * t * t * t,
          0.5 - 0.4 * t + 0.3 * t * t};
}
Eigen::Vector3d cubic_rate(double t) {
  return {0.2 - 0.3 * t + 0.09 * t * t, 0.15 * t * t, -0.4 + 0.6 * t};
}
Eigen::Vector3d cubic_acceleration(double t) {
  return {-0.3 + 0.18 * t, 0.3 * t, 0.6};
}
TrajectorySample cubic_state(double t) {
  return TrajectorySample{cubic(t), cubic_rate(t), cubic_acceleration(t)};
}

std::vector<TimedPose> points_of(const std::vector<double>& times, Eigen::Vector3d (*f)(double)) {
  std::vector<TimedPose> points;
  for (double t : times) {
    const Eigen::Vector3d p = f(t);
    points.push_back({t, {p[0], p[1], p[2]}});
  }
  return points;
}

// Trajectory is large (its points live in it): the tests keep theirs on the heap.
std::unique_ptr<Trajectory> built(const std::vector<TimedPose>& points, double t0 = kT0) {
  auto plan = std::make_unique<Trajectory>();
  const auto ok = plan->build(points, t0, workspace(), 0);
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().message());
  return plan;
}

TEST(Trajectory, IsExactOnACubicThroughUnevenlySpacedPoints) {
  const auto plan = built(points_of({0.0, 0.1, 0.35, 0.5, 0.9, 1.2, 1.6, 2.0}, cubic));
  for (double t = 0.0; t <= 2.0; t += 0.0137) {
    const auto s = plan->sample(from_seconds(kT0 + t));
    ASSERT_TRUE(s);
    EXPECT_LT((s->rpy - cubic(t)).norm(), 1e-9) << "t " << t;
    EXPECT_LT((s->rate - cubic_rate(t)).norm(), 1e-8) << "t " << t;
  }
}

Eigen::Vector3d parabola(double t) {
  return {0.1 + 0.3 * t - 0.2 * t * t, 0.05 * t * t, 1.0 - t};
}

TEST(Trajectory, ThreePointsGiveTheParabolaThroughThem) {
  const auto plan = built(points_of({0.0, 0.3, 1.0}, parabola));
  for (double t : {0.05, 0.3, 0.61, 0.99}) {
    EXPECT_LT((plan->sample(from_seconds(kT0 + t))->rpy - parabola(t)).norm(), 1e-12) << "t " << t;
  }
}

TEST(Trajectory, TwoPointsGiveTheLineBetweenThem) {
  const auto plan = built({{0.0, {0.0, 0.0, 0.0}}, {2.0, {0.2, -0.4, 1.0}}});
  const auto s = plan->sample(from_seconds(kT0 + 0.5));
  EXPECT_LT((s->rpy - Eigen::Vector3d(0.05, -0.1, 0.25)).norm(), 1e-12);
  EXPECT_LT((s->rate - Eigen::Vector3d(0.1, -0.2, 0.5)).norm(), 1e-12);
}

// Left and right of a knot: value, rate and the rate's slope agree (C2).
TEST(Trajectory, IsTwiceContinuouslyDifferentiableAtItsKnots) {
  std::vector<TimedPose> points;
  for (int i = 0; i < 12; ++i) {
    const double t = 0.1 * i + 0.013 * (i % 3);
    points.push_back({t, {0.3 * std::sin(3 * t), 0.2 * std::cos(5 * t), (i % 2) * 0.05}});
  }
  const auto plan = built(points);
  const double e = 1e-7;
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    const double knot = kT0 + points[i].t;
    const auto before = plan->sample(from_seconds(knot - e)),
               after = plan->sample(from_seconds(knot + e));
    EXPECT_LT((before->rpy - after->rpy).norm(), 1e-6) << "knot " << i;
    EXPECT_LT((before->rate - after->rate).norm(), 1e-4) << "knot " << i;
    const auto before2 = plan->sample(from_seconds(knot - 1e-4)),
               after2 = plan->sample(from_seconds(knot + 1e-4));
    const Eigen::Vector3d slope_before = (before->rate - before2->rate) / (1e-4 - e);
    const Eigen::Vector3d slope_after = (after2->rate - after->rate) / (1e-4 - e);
    EXPECT_LT((slope_before - slope_after).norm(), 0.5) << "knot " << i;
  }
}

TEST(Trajectory, HoldsNothingBeforeItsFirstPointAndTheLastPointAtRestAfterIt) {
  const auto plan = built({{0.5, {0.1, 0.0, 0.0}}, {1.0, {0.2, 0.1, 0.3}}});
  EXPECT_FALSE(plan->sample(from_seconds(kT0 + 0.4)));
  const auto after = plan->sample(from_seconds(kT0 + 7.0));
  ASSERT_TRUE(after);
  EXPECT_EQ(after->rpy, Eigen::Vector3d(0.2, 0.1, 0.3));
  EXPECT_EQ(after->rate, Eigen::Vector3d::Zero());
  EXPECT_EQ(plan->t0(), kT0);
  EXPECT_EQ(plan->t_end(), kT0 + 1.0);
  EXPECT_EQ(plan->points(), 2u);
}

TEST(Trajectory, ClampsEveryPointOntoTheWorkspaceAndSaysSo) {
  const auto plan = built({{0.0, {0.0, 0.0, 0.0}}, {1.0, {0.9, 0.0, 0.0}}, {2.0, {0.0, 0.0, 0}}});
  EXPECT_TRUE(plan->clamped());
  EXPECT_NEAR(plan->sample(from_seconds(kT0 + 1.0))->rpy[0], 0.68, 1e-12);
  const auto inside = built({{0.0, {0.1, 0.1, 0.0}}, {1.0, {0.2, 0.2, 0.0}}});
  EXPECT_FALSE(inside->clamped());
}

TEST(Trajectory, TurnsYawTheShortWayBetweenNeighbours) {
  const auto plan = built({{0.0, {0.0, 0.0, 3.1}}, {1.0, {0.0, 0.0, -3.1}}});
  const double expected = 3.1 + std::remainder(-6.2, 2 * std::numbers::pi);
  EXPECT_NEAR(plan->sample(from_seconds(kT0 + 1.0))->rpy[2], expected, 1e-12);
  EXPECT_GT(plan->sample(from_seconds(kT0 + 0.5))->rpy[2], 3.1);  // through pi, not through 0
}

TEST(Trajectory, RefusesBadPointsAndKeepsNothingOfThem) {
  Trajectory plan;
  const kinematics::Workspace ws = workspace();
  EXPECT_EQ(plan.build({}, kT0, ws, 0).error().code, TrajectoryErrc::kNoPoints);
  const std::vector<TimedPose> backwards{{0.0, {}}, {0.2, {}}, {0.1, {}}};
  const auto error = plan.build(backwards, kT0, ws, 0).error();
  EXPECT_EQ(error.code, TrajectoryErrc::kBadTime);
  EXPECT_EQ(error.point, 2u);
  EXPECT_EQ(
      error.message(),
      "points[2].t must be a finite number greater than points[1].t, with t0 + t at most 1e9");
  EXPECT_TRUE(plan.empty());
  const std::vector<TimedPose> negative{{-0.1, {}}};
  EXPECT_EQ(plan.build(negative, kT0, ws, 0).error().code, TrajectoryErrc::kBadTime);
  const std::vector<TimedPose> nan_pose{{0.0, {0.0, std::nan(""), 0.0}}};
  const auto pose_error = plan.build(nan_pose, kT0, ws, 0).error();
  EXPECT_EQ(pose_error.code, TrajectoryErrc::kBadPose);
  EXPECT_EQ(pose_error.axis, 1);
  EXPECT_EQ(plan.build(negative, std::nan(""), ws, 0).error().code, TrajectoryErrc::kBadStart);
}

// Times the loop converts to integer nanoseconds: beyond about 9.2e9 s that overflows (undefined).
TEST(Trajectory, RefusesTimesBeyondWhatTheClockConversionHolds) {
  Trajectory plan;
  const kinematics::Workspace ws = workspace();
  const std::vector<TimedPose> one{{0.0, {}}};
  EXPECT_EQ(plan.build(one, 1e300, ws, 0).error().code, TrajectoryErrc::kBadStart);
  EXPECT_EQ(plan.build(one, -1.0, ws, 0).error().code, TrajectoryErrc::kBadStart);
  const std::vector<TimedPose> far{{0.0, {}}, {1e300, {}}};
  const auto error = plan.build(far, kT0, ws, 0).error();
  EXPECT_EQ(error.code, TrajectoryErrc::kBadTime);
  EXPECT_EQ(error.point, 1u);
  EXPECT_TRUE(plan.empty());
  EXPECT_TRUE(plan.build(one, kMaxTrajectoryTime, ws, 0).has_value());
  const std::vector<TimedPose> many(kMaxTrajectoryPoints + 1);
  EXPECT_EQ(plan.build(many, kT0, ws, 0).error().code, TrajectoryErrc::kTooManyPoints);
  EXPECT_TRUE(plan.empty());
  EXPECT_FALSE(plan.sample(from_seconds(kT0)));
}

TEST(Trajectory, TakesTheLargestRequest) {
  std::vector<TimedPose> points(kMaxTrajectoryPoints);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double t = 0.01 * static_cast<double>(i);
    points[i] = {t, {0.5 * std::cos(t), 0.5 * std::sin(t), 0.0}};
  }
  const auto plan = built(points);
  EXPECT_EQ(plan->points(), kMaxTrajectoryPoints);
  EXPECT_NEAR(plan->sample(from_seconds(kT0 + 10.005))->rpy[0], 0.5 * std::cos(10.005), 1e-9);
}

// Where a new trajectory takes over, it starts from the reference followed until then (pose and
// rate), and blends into its own spline.
TEST(Trajectory, JoinsTheReferenceItTakesOverFromWithPositionAndRateContinuous) {
  auto plan = built(points_of({0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, cubic));
  const auto unjoined = built(points_of({0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, cubic));
  const TrajectorySample from{{0.2, -0.1, 0.4}, {1.0, -0.5, 0.0}};
  const double take_over = kT0 + 0.147;
  plan->join_from(from_seconds(take_over), from);
  const auto start = plan->sample(from_seconds(take_over));
  ASSERT_TRUE(start);
  EXPECT_LT((start->rpy - from.rpy).norm(), 1e-12);
  EXPECT_LT((start->rate - from.rate).norm(), 1e-12);
  // A moment earlier (a cycle that woke early): the join continued backwards, from's tangent.
  const auto earlier = plan->sample(from_seconds(take_over - 1e-4));
  ASSERT_TRUE(earlier);
  EXPECT_LT((earlier->rpy - (from.rpy - 1e-4 * from.rate)).norm(), 1e-5);
  // Once the blend is over, the spline itself.
  const double end = take_over + plan->join_seconds();
  EXPECT_GT(plan->join_seconds(), kMinJoinSeconds);  // far apart: a longer blend
  EXPECT_LE(plan->join_seconds(), kMaxJoinSeconds);
  for (double t : {end, end + 0.01, 0.6 + kT0}) {
    const auto joined = plan->sample(from_seconds(t)), spline = unjoined->sample(from_seconds(t));
    EXPECT_LT((joined->rpy - spline->rpy).norm(), 1e-6) << "t " << t;
    EXPECT_LT((joined->rate - spline->rate).norm(), 1e-5) << "t " << t;
  }
}

TEST(Trajectory, AJoinFromThePlansOwnPathLeavesItUnchanged) {
  const std::vector<double> times{0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  auto plan = built(points_of(times, cubic));
  plan->join_from(from_seconds(kT0 + 0.195), cubic_state(0.195));
  EXPECT_NEAR(plan->join_seconds(), kMinJoinSeconds, 1e-12);  // nothing to blend out
  for (double t : {0.195, 0.2, 0.25, 0.3, 0.45}) {
    EXPECT_LT((plan->sample(from_seconds(kT0 + t))->rpy - cubic(t)).norm(), 1e-9) << "t " << t;
  }
}

TEST(Trajectory, JoinKeepsPoseRateAndAccelerationContinuousAtBothEnds) {
  auto plan = built(points_of({0.0, 0.1, 0.2, 0.3, 0.4, 1.0, 2.0}, cubic));
  // Taking over from a reference that moves otherwise: a pose, rate and acceleration of its own.
  const TrajectorySample from{{0.2, -0.1, 0.4}, {0.5, -0.3, 0.2}, {4.0, -2.0, 1.0}};
  plan->join_from(from_seconds(kT0 + 0.12), from);
  const auto start = plan->sample(from_seconds(kT0 + 0.12));
  EXPECT_LT((start->rpy - from.rpy).norm(), 1e-12);
  EXPECT_LT((start->rate - from.rate).norm(), 1e-12);
  EXPECT_LT((start->acceleration - from.acceleration).norm(), 1e-9);
  // The blend ends on the plan's own path: the cubic, with its rate and acceleration.
  const double end = 0.12 + plan->join_seconds();
  constexpr double kEps = 1e-6;  // s
  const auto before = plan->sample(from_seconds(kT0 + end - kEps));
  const auto after = plan->sample(from_seconds(kT0 + end + kEps));
  EXPECT_LT((before->rpy - cubic(end - kEps)).norm(), 1e-9);
  EXPECT_LT((before->rate - cubic_rate(end - kEps)).norm(), 1e-6);
  EXPECT_LT((before->acceleration - cubic_acceleration(end - kEps)).norm(), 1e-3);
  EXPECT_LT((after->acceleration - cubic_acceleration(end + kEps)).norm(), 1e-9);
}

// The jerk of the reference through a join: the blend's own stays within kJoinJerk, on top of the
// path's (the cubic's: 0.18 and 0.3 rad/s³).
TEST(Trajectory, AJoinKeepsTheJerkWithinItsBound) {
  for (const TrajectorySample& from :
       {TrajectorySample{{0.2, -0.1, 0.4}, {0.5, -0.3, 0.2}, {4.0, -2.0, 1.0}},
        TrajectorySample{{0.101, -0.2, 0.5}, {0.2, 0.0, -0.4}, {0.0, 0.0, 0.0}},
        TrajectorySample{{-0.3, 0.3, 2.0}, {-3.0, 2.0, 1.0}, {-20.0, 15.0, 0.0}}}) {
    auto plan = built(points_of({0.0, 0.5, 1.0, 1.5, 2.0}, cubic));
    plan->join_from(from_seconds(kT0), from);
    constexpr double dt = 1e-3;
    double worst = 0.0;
    for (double t = 0.0; t < plan->join_seconds(); t += dt) {
      const auto a = plan->sample(from_seconds(kT0 + t)),
                 b = plan->sample(from_seconds(kT0 + t + dt));
      worst = std::max(worst, ((b->acceleration - a->acceleration) / dt).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(plan->join_seconds(), kMaxJoinSeconds);
    EXPECT_LE(worst, kJoinJerk + 1.0) << "from roll " << from.rpy[0];
    EXPECT_GT(worst, 0.0);
  }
}

TEST(Trajectory, JoinsItsLastPointAtRest) {
  auto plan = built(points_of({0.0, 0.1, 0.2, 0.3}, cubic));
  plan->join_from(from_seconds(kT0 + 0.25), cubic_state(0.25));
  EXPECT_LT((plan->sample(from_seconds(kT0 + 0.3))->rpy - cubic(0.3)).norm(), 1e-12);
  EXPECT_EQ(plan->sample(from_seconds(kT0 + 0.3))->rate, Eigen::Vector3d::Zero());
}

TEST(Trajectory, JoinsALastPointAlreadyPastAtRest) {
  auto plan = built({{0.0, {0.1, 0.0, 0.0}}, {0.1, {0.2, 0.0, 0.0}}});
  const TrajectorySample from{{0.0, 0.0, 0.0}, {0.5, 0.0, 0.0}};
  plan->join_from(from_seconds(kT0 + 0.5), from);
  EXPECT_LT((plan->sample(from_seconds(kT0 + 0.5))->rate - from.rate).norm(), 1e-12);
  const auto end = plan->sample(from_seconds(kT0 + 0.5 + plan->join_seconds() + 1e-6));
  EXPECT_NEAR(end->rpy[0], 0.2, 1e-12);
  EXPECT_EQ(end->rate, Eigen::Vector3d::Zero());
  EXPECT_EQ(plan->t_end(), kT0 + 0.1);  // the client's last point, as it sent it
}

TEST(Trajectory, ContinuesTheYawTurnItTakesOverOnByWholeTurns) {
  auto plan = built({{0.0, {0.0, 0.0, 0.1}}, {1.0, {0.0, 0.0, 0.2}}, {2.0, {0.0, 0.0, 0.3}}});
  const double turn = 2 * std::numbers::pi;
  plan->join_from(from_seconds(kT0 + 0.5),
                  TrajectorySample{{0.0, 0.0, 0.15 + 2 * turn}, {0.0, 0.0, 0.1}});
  EXPECT_NEAR(plan->sample(from_seconds(kT0 + 0.5))->rpy[2], 0.15 + 2 * turn, 1e-12);
  EXPECT_NEAR(plan->sample(from_seconds(kT0 + 2.0))->rpy[2], 0.3 + 2 * turn, 1e-12);
}

}  // namespace
}  // namespace bytewrist::control
