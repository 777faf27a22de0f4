// Closed-form inverse kinematics: branch, multi-turn unwrapping, and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/orientation.hpp"
#include "kinematics/table1.hpp"

namespace bytewrist::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(InverseKinematics, RejectsAPoseTheLinkageCannotReach) {
  const auto ik = test::table1().inverse(Eigen::Vector3d{0.9, 0.0, 0.0});
  ASSERT_FALSE(ik);
  EXPECT_EQ(ik.error().code, KinematicsErrc::kUnreachable);
  EXPECT_GT(ik.error().value, 1.0);
  EXPECT_NE(ik.error().message().find("unreachable"), std::string::npos);
}

TEST(InverseKinematics, RejectsNonFiniteInput) {
  const double inf = std::numeric_limits<double>::infinity();
  const auto ik = test::table1().inverse(Eigen::Vector3d{0.0, inf, 0.0});
  ASSERT_FALSE(ik);
  EXPECT_EQ(ik.error().code, KinematicsErrc::kNonFiniteInput);
}

TEST(InverseKinematics, RejectsANonFiniteReference) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto ik = test::table1().inverse(Eigen::Vector3d::Zero(), Eigen::Vector3d{0, nan, 0});
  ASSERT_FALSE(ik);
  EXPECT_EQ(ik.error().code, KinematicsErrc::kNonFiniteInput);
}

TEST(InverseKinematics, TakesTheHomeBranch) {
  const auto ik = test::table1().inverse(Eigen::Vector3d{0.4, -0.5, 0.3});
  ASSERT_TRUE(ik);
  for (int i = 0; i < 3; ++i) EXPECT_GT(std::cos(ik->phi[i]), 0.0);
}

TEST(InverseKinematics, PureYawTurnsAllThreeLinkagesByTheYaw) {
  const double yaw = -5.5 * kPi;  // several turns
  const auto ik = test::table1().inverse(Eigen::Vector3d{0.0, 0.0, yaw});
  ASSERT_TRUE(ik);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ik->theta[i], home_theta()[i] + yaw, 1e-12);
}

TEST(InverseKinematics, UnwrapsEachThetaNearTheReference) {
  const Eigen::Vector3d rpy{0.1, 0.2, 0.3};
  const auto plain = test::table1().inverse(rpy);
  ASSERT_TRUE(plain);
  const Eigen::Vector3d turns{2 * 2 * kPi, -1 * 2 * kPi, 3 * 2 * kPi};
  const auto shifted =
      test::table1().inverse(rpy, plain->theta + turns + Eigen::Vector3d::Constant(0.5));
  ASSERT_TRUE(shifted);
  EXPECT_LT((shifted->theta - (plain->theta + turns)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(InverseKinematics, GivesContinuousThetaWhenYawCrossesPi) {
  // The yaw command wraps from +pi to -pi; tracking the previous theta keeps every linkage moving
  // by the small step instead of spinning it by 2 pi.
  Eigen::Vector3d theta = test::table1().inverse(Eigen::Vector3d{0.2, -0.3, kPi - 0.3})->theta;
  for (double yaw = kPi - 0.3; yaw < kPi + 0.3; yaw += 0.01) {
    const double wrapped = std::remainder(yaw, 2 * kPi);  // in [-pi, pi]
    const auto ik = test::table1().inverse(Eigen::Vector3d{0.2, -0.3, wrapped}, theta);
    ASSERT_TRUE(ik);
    EXPECT_LT((ik->theta - theta).cwiseAbs().maxCoeff(), 0.05) << "at yaw " << yaw;
    theta = ik->theta;
  }
}

TEST(InverseKinematics, MatrixAndRpyFormsAgree) {
  const Eigen::Vector3d rpy{-0.3, 0.25, 2.5};
  const Eigen::Vector3d ref = home_theta() + Eigen::Vector3d::Constant(2.5);
  const auto from_rpy = test::table1().inverse(rpy, ref);
  const auto from_matrix = test::table1().inverse_rotation(rotation_from_rpy(rpy), ref);
  ASSERT_TRUE(from_rpy && from_matrix);
  EXPECT_EQ(from_rpy->theta, from_matrix->theta);
}

}  // namespace
}  // namespace bytewrist::kinematics
