// The tilt limit and the projection of setpoints onto it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "bytewrist/kinematics/workspace.hpp"

namespace bytewrist::kinematics {
namespace {

TEST(Workspace, ContainsATiltStrictlyInsideTheRadius) {
  const Workspace w = *Workspace::create(0.7, 0.02);
  EXPECT_TRUE(w.contains({0.48, 0.48, 5.0}));
  EXPECT_FALSE(w.contains({0.7, 0.0, 0.0}));  // the limit itself is outside (strict)
  EXPECT_FALSE(w.contains({0.5, 0.5, 0.0}));
}

TEST(Workspace, DoesNotContainNonFinitePoses) {
  const Workspace w = *Workspace::create(0.7, 0.02);
  EXPECT_FALSE(w.contains({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}));
}

TEST(Workspace, LeavesAPoseWithinTheMarginUnchanged) {
  const Workspace w = *Workspace::create(0.7, 0.02);
  const Eigen::Vector3d rpy{0.3, -0.4, 2.0};
  EXPECT_EQ(*w.project(rpy), rpy);
}

TEST(Workspace, ClampsASetpointOutsideTheWorkspaceOntoTheMarginCircleKeepingYaw) {
  const Workspace w = *Workspace::create(0.7, 0.02);
  const auto p = w.project({0.9, -1.2, -3.0});
  ASSERT_TRUE(p);
  EXPECT_NEAR(std::hypot((*p)[0], (*p)[1]), 0.68, 1e-15);
  EXPECT_NEAR((*p)[0] / (*p)[1], 0.9 / -1.2, 1e-15);  // same direction
  EXPECT_EQ((*p)[2], -3.0);
}

TEST(Workspace, ProjectionNeverReturnsAPointOutsideTheLimit) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> log_magnitude(-300.0, 300.0);
  std::uniform_real_distribution<double> direction(0.0, 2 * std::numbers::pi);
  for (double margin : {0.02, 0.0, 1e-17}) {
    const Workspace w = *Workspace::create(0.7, margin);
    for (int k = 0; k < 100000; ++k) {
      const double r =
          k % 3 == 0 ? 0.7 * (1 + (k % 7 - 3) * 1e-16) : std::pow(10.0, log_magnitude(rng) / 100);
      const double a = direction(rng);
      const auto p = w.project({r * std::cos(a), r * std::sin(a), 0.0});
      ASSERT_TRUE(p);
      ASSERT_TRUE(w.contains(*p)) << "r " << r << " margin " << margin;
    }
  }
}

TEST(Workspace, ProjectionRejectsNonFiniteInput) {
  const Workspace w = *Workspace::create(0.7, 0.02);
  const auto p = w.project({0.1, std::numeric_limits<double>::infinity(), 0.0});
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, WorkspaceErrc::kNonFiniteInput);
}

TEST(Workspace, RejectsInvalidLimits) {
  EXPECT_FALSE(Workspace::create(0.0, 0.0));
  EXPECT_FALSE(Workspace::create(0.7, 0.7));
  EXPECT_FALSE(Workspace::create(0.7, -0.01));
  EXPECT_FALSE(Workspace::create(std::numeric_limits<double>::quiet_NaN(), 0.02));
}

}  // namespace
}  // namespace bytewrist::kinematics
