// Forward kinematics by Newton on SO(3): exactness at home, warm starts, multi-turn yaw, errors.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <numbers>

#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/orientation.hpp"
#include "kinematics/table1.hpp"

namespace bytewrist::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ForwardKinematics, ReturnsExactlyTheZeroPoseAtHome) {
  const auto fk = test::table1().forward(home_theta());
  ASSERT_TRUE(fk) << fk.error().message();
  EXPECT_EQ(fk->rpy[0], 0.0);  // the paper's eq. 6 sign error would give roll = pi here
  EXPECT_EQ(fk->rpy[1], 0.0);
  EXPECT_EQ(fk->rpy[2], 0.0);
  EXPECT_EQ(fk->phi, Eigen::Vector3d::Zero());
}

TEST(ForwardKinematics, ReturnsAProperRotation) {
  const auto ik = test::table1().inverse(Eigen::Vector3d{0.3, -0.4, 2.0});
  ASSERT_TRUE(ik);
  const auto fk = test::table1().forward(ik->theta);
  ASSERT_TRUE(fk);
  EXPECT_NEAR(fk->R.determinant(), 1.0, 1e-14);
  EXPECT_LT((fk->R.transpose() * fk->R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

TEST(ForwardKinematics, WarmStartFromTheNeighbouringPoseConvergesToTheSamePose) {
  const Eigen::Vector3d rpy{0.25, -0.35, 1.2};
  const auto ik = test::table1().inverse(rpy);
  const auto near_ik = test::table1().inverse(Eigen::Vector3d{0.24, -0.34, 1.19});
  ASSERT_TRUE(near_ik);
  const auto near = test::table1().forward(near_ik->theta);
  ASSERT_TRUE(ik && near);
  const auto fk = test::table1().forward(ik->theta, *near);
  ASSERT_TRUE(fk) << fk.error().message();
  EXPECT_LT((fk->rpy - rpy).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(fk->iterations, 4);
}

TEST(ForwardKinematics, KeepsYawMultiTurnWithoutAReference) {
  const Eigen::Vector3d rpy{0.1, 0.2, 3 * 2 * kPi + 0.4};
  const auto ik = test::table1().inverse(rpy);
  ASSERT_TRUE(ik);
  const auto fk = test::table1().forward(ik->theta);
  ASSERT_TRUE(fk);
  EXPECT_NEAR(fk->rpy[2], rpy[2], 1e-12);
}

TEST(ForwardKinematics, UnwrapsYawNearThePreviousSolution) {
  const auto previous =
      test::table1().forward(test::table1().inverse(Eigen::Vector3d{0.0, 0.1, kPi - 0.01})->theta);
  ASSERT_TRUE(previous);
  // Across +pi: theta wrapped back by one turn must still give a yaw just above pi.
  const Eigen::Vector3d theta =
      test::table1().inverse(Eigen::Vector3d{0.0, 0.1, kPi + 0.01})->theta -
      Eigen::Vector3d::Constant(2 * kPi);
  const auto fk = test::table1().forward(theta, *previous);
  ASSERT_TRUE(fk);
  EXPECT_NEAR(fk->rpy[2], kPi + 0.01, 1e-12);
}

TEST(ForwardKinematics, ReportsTheConditioningAwayFromSingularities) {
  const auto home = test::table1().forward(home_theta());
  ASSERT_TRUE(home);
  EXPECT_GT(home->conditioning, 0.55);
  EXPECT_LE(home->conditioning, 1.0 + 1e-12);
}

TEST(ForwardKinematics, RejectsNonFiniteTheta) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto fk = test::table1().forward(Eigen::Vector3d{0.0, nan, 2.0});
  ASSERT_FALSE(fk);
  EXPECT_EQ(fk.error().code, KinematicsErrc::kNonFiniteInput);
}

TEST(ForwardKinematics, RejectsANonFiniteWarmStart) {
  FkSolution bad;
  bad.R = Eigen::Matrix3d::Constant(std::numeric_limits<double>::infinity());
  bad.rpy.setZero();
  const auto fk = test::table1().forward(home_theta(), bad);
  ASSERT_FALSE(fk);
  EXPECT_EQ(fk.error().code, KinematicsErrc::kNonFiniteInput);
}

TEST(ForwardKinematics, FailsWithATypedErrorWhenTheLinkagesCannotBeAssembled) {
  // All three linkages on top of each other: no platform satisfies the three constraints.
  const auto fk = test::table1().forward(Eigen::Vector3d{0.0, 0.0, 0.0});
  ASSERT_FALSE(fk);
  EXPECT_TRUE(fk.error().code == KinematicsErrc::kNotConverged ||
              fk.error().code == KinematicsErrc::kSingular ||
              fk.error().code == KinematicsErrc::kOffHomeBranch)
      << fk.error().message();
  EXPECT_FALSE(fk.error().message().empty());
}

}  // namespace
}  // namespace bytewrist::kinematics
