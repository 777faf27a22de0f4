// The theta <-> motor mapping: nested stages, directions, offsets, velocities and torques.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::kinematics {
namespace {

Eigen::Vector3d random_vector(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(-3.0, 3.0);
  return {d(rng), d(rng), d(rng)};
}

TEST(Actuation, NestedMotorsReadZeroAtHome) {
  EXPECT_EQ(ActuationMap::nested().motor_from_theta(home_theta()), Eigen::Vector3d::Zero());
}

TEST(Actuation, NestedMotorsMeasureEachLinkageRelativeToThePreviousStage) {
  const Eigen::Vector3d motor =
      ActuationMap::nested().motor_from_theta(home_theta() + Eigen::Vector3d{0.1, 0.5, -0.2});
  EXPECT_NEAR(motor[0], 0.1, 1e-15);
  EXPECT_NEAR(motor[1], 0.4, 1e-15);
  EXPECT_NEAR(motor[2], -0.7, 1e-15);
}

TEST(Actuation, PureYawMovesOnlyTheFirstMotor) {
  const Eigen::Vector3d motor =
      ActuationMap::nested().motor_from_theta(home_theta() + Eigen::Vector3d::Constant(1.3));
  EXPECT_NEAR(motor[0], 1.3, 1e-15);
  EXPECT_NEAR(motor[1], 0.0, 1e-15);
  EXPECT_NEAR(motor[2], 0.0, 1e-15);
}

TEST(Actuation, AppliesDirectionAndZeroOffset) {
  const auto map = ActuationMap::create(kNestedActuation, {-1, 1, -1}, {0.5, -0.25, 2.0});
  ASSERT_TRUE(map);
  const Eigen::Vector3d motor =
      map->motor_from_theta(home_theta() + Eigen::Vector3d{0.1, 0.5, -0.2});
  EXPECT_NEAR(motor[0], 0.5 - 0.1, 1e-15);
  EXPECT_NEAR(motor[1], -0.25 + 0.4, 1e-15);
  EXPECT_NEAR(motor[2], 2.0 + 0.7, 1e-15);
}

TEST(Actuation, PositionVelocityAndTorqueRoundTrip) {
  const ActuationMatrix skewed{{{2, 0.5, 0}, {-1, 1, 0.3}, {0, -1, 1}}};
  const auto map = ActuationMap::create(skewed, {1, -1, -1}, {0.1, 0.2, -0.3});
  ASSERT_TRUE(map);
  std::mt19937_64 rng(5);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d x = random_vector(rng);
    EXPECT_LT((map->theta_from_motor(map->motor_from_theta(x)) - x).norm(), 1e-13);
    EXPECT_LT((map->motor_from_theta(map->theta_from_motor(x)) - x).norm(), 1e-13);
    EXPECT_LT(
        (map->theta_rate_from_motor_velocity(map->motor_velocity_from_theta_rate(x)) - x).norm(),
        1e-13);
    EXPECT_LT(
        (map->motor_torque_from_theta_torque(map->theta_torque_from_motor_torque(x)) - x).norm(),
        1e-13);
  }
}

TEST(Actuation, TorquesConserveVirtualWork) {
  // tau_theta . theta_dot must equal tau_motor . motor_velocity: the transpose relation.
  const auto map = ActuationMap::create(kNestedActuation, {1, -1, 1}, {0, 0, 0});
  ASSERT_TRUE(map);
  std::mt19937_64 rng(6);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d theta_rate = random_vector(rng);
    const Eigen::Vector3d motor_torque = random_vector(rng);
    EXPECT_NEAR(map->theta_torque_from_motor_torque(motor_torque).dot(theta_rate),
                motor_torque.dot(map->motor_velocity_from_theta_rate(theta_rate)), 1e-12);
  }
}

TEST(Actuation, VelocitiesIgnoreTheZeroOffset) {
  const auto map = ActuationMap::create(kNestedActuation, {1, 1, 1}, {5, 5, 5});
  ASSERT_TRUE(map);
  EXPECT_EQ(map->motor_velocity_from_theta_rate(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero());
}

TEST(Actuation, RejectsASingularMatrix) {
  const ActuationMatrix singular{{{1, 0, 0}, {-1, 1, 0}, {0, 1, 0}}};
  const auto map = ActuationMap::create(singular, {1, 1, 1}, {0, 0, 0});
  ASSERT_FALSE(map);
  EXPECT_EQ(map.error().code, ActuationErrc::kNotInvertible);
}

TEST(Actuation, RejectsADirectionOtherThanPlusOrMinusOne) {
  const auto map = ActuationMap::create(kNestedActuation, {1, 0, 1}, {0, 0, 0});
  ASSERT_FALSE(map);
  EXPECT_EQ(map.error().code, ActuationErrc::kBadDirection);
  EXPECT_EQ(map.error().motor, 1);
  EXPECT_NE(map.error().message().find("motor 2"), std::string::npos);
}

TEST(Actuation, RejectsANonFiniteOffsetOrMatrixEntry) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ActuationMap::create(kNestedActuation, {1, 1, 1}, {0, nan, 0}).error().code,
            ActuationErrc::kNonFinite);
  const ActuationMatrix bad{{{1, 0, 0}, {-1, nan, 0}, {0, -1, 1}}};
  EXPECT_EQ(ActuationMap::create(bad, {1, 1, 1}, {0, 0, 0}).error().code,
            ActuationErrc::kNonFinite);
}

}  // namespace
}  // namespace bytewrist::kinematics
