// The analytic Jacobians against central differences of FK, and the inverse velocity maps.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/orientation.hpp"
#include "kinematics/table1.hpp"

namespace bytewrist::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kStep = 1e-5;  // central difference: truncation ~1e-10, rounding ~1e-11

struct Pose {
  Eigen::Vector3d theta;
  FkSolution fk;
};

std::vector<Pose> sample_poses(int count) {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Pose> poses;
  for (int k = 0; k < count; ++k) {
    const double r = 0.7 * std::sqrt(unit(rng));
    const double direction = 2 * kPi * unit(rng);
    const Eigen::Vector3d rpy{r * std::cos(direction), r * std::sin(direction),
                              (unit(rng) - 0.5) * 4 * kPi};
    const Eigen::Vector3d theta = test::table1().inverse(rpy)->theta;
    poses.push_back({theta, *test::table1().forward(theta)});
  }
  return poses;
}

FkSolution solve(const Eigen::Vector3d& theta, const FkSolution& near) {
  const auto fk = test::table1().forward(theta, near);
  EXPECT_TRUE(fk);
  return *fk;
}

TEST(Jacobian, RpyRateJacobianMatchesACentralDifferenceOfForwardKinematics) {
  double worst = 0.0;
  for (const Pose& pose : sample_poses(500)) {
    const auto J = test::table1().rpy_rate_jacobian(pose.theta, pose.fk.R);
    ASSERT_TRUE(J) << J.error().message();
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d dt = Eigen::Vector3d::Unit(j) * kStep;
      const Eigen::Vector3d column =
          (solve(pose.theta + dt, pose.fk).rpy - solve(pose.theta - dt, pose.fk).rpy) / (2 * kStep);
      worst = std::max(worst, (J->col(j) - column).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst, 1e-8);
}

TEST(Jacobian, OmegaJacobianMatchesACentralDifferenceOfTheRotation) {
  double worst = 0.0;
  for (const Pose& pose : sample_poses(500)) {
    const auto J = test::table1().omega_jacobian(pose.theta, pose.fk.R);
    ASSERT_TRUE(J) << J.error().message();
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d dt = Eigen::Vector3d::Unit(j) * kStep;
      const Eigen::Matrix3d plus = solve(pose.theta + dt, pose.fk).R;
      const Eigen::Matrix3d minus = solve(pose.theta - dt, pose.fk).R;
      const Eigen::AngleAxisd turn(plus * minus.transpose());  // exp([omega]x * 2 step)
      const Eigen::Vector3d column = turn.axis() * turn.angle() / (2 * kStep);
      worst = std::max(worst, (J->col(j) - column).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst, 1e-8);
}

TEST(Jacobian, ThetaRateFromOmegaInvertsTheOmegaJacobian) {
  const Eigen::Vector3d theta_rate{0.3, -1.2, 0.7};
  for (const Pose& pose : sample_poses(100)) {
    const Eigen::Vector3d omega =
        *test::table1().omega_jacobian(pose.theta, pose.fk.R) * theta_rate;
    const auto back = test::table1().theta_rate_from_omega(pose.theta, pose.fk.R, omega);
    ASSERT_TRUE(back);
    EXPECT_LT((*back - theta_rate).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Jacobian, ThetaRateFromRpyRateInvertsTheRpyRateJacobian) {
  const Eigen::Vector3d theta_rate{-0.4, 0.9, 1.5};
  for (const Pose& pose : sample_poses(100)) {
    const Eigen::Vector3d rpy_rate =
        *test::table1().rpy_rate_jacobian(pose.theta, pose.fk.R) * theta_rate;
    const auto back = test::table1().theta_rate_from_rpy_rate(pose.theta, pose.fk.R, rpy_rate);
    ASSERT_TRUE(back);
    EXPECT_LT((*back - theta_rate).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Jacobian, PureYawRateTurnsAllLinkagesEqually) {
  const auto rate = test::table1().theta_rate_from_rpy_rate(
      home_theta(), Eigen::Matrix3d::Identity(), Eigen::Vector3d{0, 0, 2.0});
  ASSERT_TRUE(rate);
  EXPECT_LT((*rate - Eigen::Vector3d::Constant(2.0)).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Jacobian, ConditioningMatchesTheForwardSolution) {
  for (const Pose& pose : sample_poses(20)) {
    EXPECT_NEAR(test::table1().conditioning(pose.theta, pose.fk.R), pose.fk.conditioning, 1e-12);
  }
}

TEST(Jacobian, RejectsNonFiniteInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d theta{0.0, nan, 2.0};
  EXPECT_EQ(test::table1().omega_jacobian(theta, Eigen::Matrix3d::Identity()).error().code,
            KinematicsErrc::kNonFiniteInput);
  EXPECT_EQ(test::table1().rpy_rate_jacobian(theta, Eigen::Matrix3d::Identity()).error().code,
            KinematicsErrc::kNonFiniteInput);
  EXPECT_EQ(test::table1()
                .theta_rate_from_omega(home_theta(), Eigen::Matrix3d::Identity(),
                                       Eigen::Vector3d{nan, 0, 0})
                .error()
                .code,
            KinematicsErrc::kNonFiniteInput);
  EXPECT_EQ(test::table1().conditioning(theta, Eigen::Matrix3d::Identity()), 0.0);
}

TEST(Jacobian, ReportsASingularLegInsteadOfDividingByZero) {
  // Leg 1's platform joint turned so that cos phi_1 = 0: B_11 = 0, theta_dot_1 is undetermined.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d theta = home_theta();
  const auto rate = test::table1().theta_rate_from_omega(theta, R, Eigen::Vector3d{1, 0, 0});
  ASSERT_FALSE(rate);
  EXPECT_EQ(rate.error().code, KinematicsErrc::kSingular);
}

}  // namespace
}  // namespace bytewrist::kinematics
