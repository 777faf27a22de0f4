// FK(IK(rpy)) = rpy and IK(FK(theta)) = theta over the whole workspace and many yaw turns.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/workspace.hpp"
#include "kinematics/table1.hpp"

namespace bytewrist::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 0.7;
constexpr int kSamples = 100000;
constexpr double kTolerance = 1e-12;

// Poses uniform over the tilt disk, yaw over four turns each way plus the +-pi boundary exactly.
std::vector<Eigen::Vector3d> random_poses(unsigned seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> yaw(-8 * kPi, 8 * kPi);
  const double boundary[] = {kPi,
                             -kPi,
                             std::nextafter(kPi, 0.0),
                             -std::nextafter(kPi, 0.0),
                             kPi + 1e-9,
                             -kPi - 1e-9,
                             3 * kPi,
                             -3 * kPi};
  std::vector<Eigen::Vector3d> poses;
  poses.reserve(count);
  for (int k = 0; k < count; ++k) {
    const double r = kRadius * std::sqrt(unit(rng)) * (1.0 - 1e-12);
    const double direction = 2 * kPi * unit(rng);
    const double y = k % 10 == 0 ? boundary[(k / 10) % 8] : yaw(rng);
    poses.push_back({r * std::cos(direction), r * std::sin(direction), y});
  }
  return poses;
}

TEST(RoundTrip, ForwardOfInverseReturnsThePoseOverTheWorkspaceAndAllYaws) {
  double worst = 0.0;
  for (const Eigen::Vector3d& rpy : random_poses(20261214, kSamples)) {
    const auto ik = test::table1().inverse(rpy);
    ASSERT_TRUE(ik) << ik.error().message() << " at " << rpy.transpose();
    const auto fk = test::table1().forward(ik->theta);
    ASSERT_TRUE(fk) << fk.error().message() << " at " << rpy.transpose();
    worst = std::max(worst, (fk->rpy - rpy).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, kTolerance);
}

TEST(RoundTrip, InverseOfForwardReturnsTheThetaOverTheWorkspaceAndAllYaws) {
  // Thetas drawn around home + yaw; those whose pose lies inside the workspace are checked.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> offset(-1.0, 1.0);
  std::uniform_real_distribution<double> yaw(-8 * kPi, 8 * kPi);
  const Workspace workspace = *Workspace::create(kRadius, 0.0);
  int checked = 0;
  double worst = 0.0;
  for (int attempt = 0; checked < kSamples && attempt < 20 * kSamples; ++attempt) {
    const Eigen::Vector3d theta = home_theta() + Eigen::Vector3d::Constant(yaw(rng)) +
                                  Eigen::Vector3d{offset(rng), offset(rng), offset(rng)};
    const auto fk = test::table1().forward(theta);
    if (!fk || !workspace.contains(fk->rpy)) continue;
    const auto ik = test::table1().inverse(fk->rpy, theta);
    ASSERT_TRUE(ik) << ik.error().message();
    worst = std::max(worst, (ik->theta - theta).cwiseAbs().maxCoeff());
    ++checked;
  }
  EXPECT_EQ(checked, kSamples);
  EXPECT_LE(worst, kTolerance);
}

TEST(RoundTrip, WarmStartedForwardFollowsATrajectoryAcrossThePiBoundary) {
  // A slow yaw spin over two turns with a tilt circle: each FK is warm-started from the previous.
  auto previous = test::table1().forward(home_theta());
  ASSERT_TRUE(previous);
  Eigen::Vector3d theta = home_theta();
  double worst = 0.0;
  for (int k = 1; k <= 4000; ++k) {
    const double t = k * 1e-3;
    const Eigen::Vector3d rpy{0.6 * std::cos(7 * t), 0.6 * std::sin(7 * t), 4 * kPi * t};
    const auto ik = test::table1().inverse(rpy, theta);
    ASSERT_TRUE(ik);
    theta = ik->theta;
    const auto fk = test::table1().forward(theta, *previous);
    ASSERT_TRUE(fk) << fk.error().message();
    worst = std::max(worst, (fk->rpy - rpy).cwiseAbs().maxCoeff());
    previous = fk;
  }
  EXPECT_LE(worst, kTolerance);
}

TEST(RoundTrip, ConditioningStaysAwayFromSingularityOverTheWorkspace) {
  double lowest = 1.0;
  for (const Eigen::Vector3d& rpy : random_poses(7, 20000)) {
    const auto fk = test::table1().forward(test::table1().inverse(rpy)->theta);
    ASSERT_TRUE(fk);
    lowest = std::min(lowest, fk->conditioning);
  }
  EXPECT_GE(lowest, 0.55);
}

}  // namespace
}  // namespace bytewrist::kinematics
