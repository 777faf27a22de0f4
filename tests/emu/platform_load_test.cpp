// The load model: gravity's torque, the potential it derives from, the mass matrix.
#include "bytewrist/emu/platform_load.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace bytewrist::emu {
namespace {

namespace kin = kinematics;

const kin::Kinematics kKinematics = *kin::Kinematics::create(kin::Geometry{});
const kin::ActuationMap kNested = kin::ActuationMap::nested();

PlatformLoad load_with(const LoadParams& params) {
  return *PlatformLoad::create(kKinematics, kNested, params);
}

Eigen::Vector3d motors_at(const Eigen::Vector3d& rpy) {
  return kNested.motor_from_theta(kKinematics.inverse(rpy)->theta);
}

LoadParams horizontal() {
  LoadParams params;
  params.gravity = {-9.81, 0.0, 0.0};
  return params;
}

TEST(PlatformLoad, UprightAtHomeGravityExertsNoTorque) {
  const auto terms = load_with(LoadParams{}).at(motors_at({0, 0, 0}));
  ASSERT_TRUE(terms.has_value());
  EXPECT_NEAR(terms->gravity_torque.norm(), 0.0, 1e-15);
  EXPECT_NEAR(terms->potential, 0.4 * 9.81 * 0.03, 1e-12);
}

TEST(PlatformLoad, GravityTorqueAtHomeIsTheJacobianTransposeOfTheWeightsMoment) {
  const auto terms = load_with(horizontal()).at(motors_at({0, 0, 0}));
  ASSERT_TRUE(terms.has_value());
  // At home R = I: the centre of mass (0, 0, 0.03) m under 0.4 kg · (-9.81, 0, 0) m/s² has the
  // moment c x m g = (0, -0.117720, 0) N·m. The nested stages give theta_dot = L q_dot with L the
  // lower triangle of ones, so J = J_theta L.
  const Eigen::Vector3d moment(0.0, -0.03 * 0.4 * 9.81, 0.0);
  Eigen::Matrix3d lower_ones;
  lower_ones << 1, 0, 0, 1, 1, 0, 1, 1, 1;
  const Eigen::Vector3d theta = kin::home_theta();
  const Eigen::Matrix3d j_theta = *kKinematics.omega_jacobian(theta, Eigen::Matrix3d::Identity());
  const Eigen::Vector3d expected = (j_theta * lower_ones).transpose() * moment;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(terms->gravity_torque[i], expected[i], 1e-12) << i;
  EXPECT_GT(terms->gravity_torque.norm(), 0.05);
}

// tau_g . dq = -dU: gravity's torque does the work the potential loses, along any direction,
// central differences over 1e-4 rad of motor travel.
TEST(PlatformLoad, GravityTorqueDoesTheVirtualWorkOfThePotential) {
  for (const LoadParams& params : {LoadParams{}, horizontal()}) {
    const PlatformLoad load = load_with(params);
    for (const Eigen::Vector3d& rpy : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, -0.2, 0.5),
                                       Eigen::Vector3d(-0.5, 0.4, -1.0)}) {
      const Eigen::Vector3d q = motors_at(rpy);
      const auto terms = load.at(q);
      ASSERT_TRUE(terms.has_value());
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3d dq = 1e-4 * Eigen::Vector3d::Unit(axis);
        const double du = load.at(q + dq)->potential - load.at(q - dq)->potential;
        EXPECT_NEAR(terms->gravity_torque.dot(2 * dq), -du, 1e-10)
            << "rpy " << rpy.transpose() << " axis " << axis;
      }
    }
  }
}

TEST(PlatformLoad, MassMatrixIsSymmetricPositiveDefiniteOverTheWorkspace) {
  const PlatformLoad load = load_with(LoadParams{});
  int poses = 0;
  for (double tilt : {0.0, 0.25, 0.5, 0.68}) {
    for (int k = 0; k < 8; ++k) {
      for (double yaw : {-2.0, 0.0, 1.0}) {
        const double a = k * M_PI / 4;
        const auto terms = load.at(motors_at({tilt * std::cos(a), tilt * std::sin(a), yaw}));
        ASSERT_TRUE(terms.has_value());
        const Eigen::Matrix3d m = terms->mass + 5e-4 * Eigen::Matrix3d::Identity();
        EXPECT_LE((m - m.transpose()).cwiseAbs().maxCoeff(), 1e-18);
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(m);
        EXPECT_GT(eigen.eigenvalues().minCoeff(), 5e-4 * (1 - 1e-12));  // the load adds, >= 0
        ++poses;
      }
    }
  }
  EXPECT_EQ(poses, 96);
}

// The kinetic energy the mass matrix gives is the rigid body's, 1/2 omega . I_world omega.
TEST(PlatformLoad, MassMatrixGivesThePlatformsKineticEnergy) {
  const auto terms = load_with(LoadParams{}).at(motors_at({0.2, 0.4, 0.3}));
  ASSERT_TRUE(terms.has_value());
  const Eigen::Vector3d q_dot(1.0, -2.0, 0.5);
  const Eigen::Vector3d omega = terms->jacobian * q_dot;
  const Eigen::Matrix3d r = terms->fk.R;
  const Eigen::Vector3d body = r.transpose() * omega;
  const double expected =
      0.5 * (6e-4 * body.x() * body.x() + 6e-4 * body.y() * body.y() + 3e-4 * body.z() * body.z());
  EXPECT_NEAR(0.5 * q_dot.dot(terms->mass * q_dot), expected, 1e-15);
}

TEST(PlatformLoad, PositionsWithoutAPoseAreAnErrorNotANan) {
  const PlatformLoad load = load_with(LoadParams{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(load.at({nan, 0.0, 0.0}).has_value());
  EXPECT_FALSE(load.at({0.0, std::numeric_limits<double>::infinity(), 0.0}).has_value());
}

TEST(PlatformLoad, RejectsParametersNoRigidBodyHas) {
  LoadParams negative;
  negative.mass = -0.1;
  EXPECT_EQ(PlatformLoad::create(kKinematics, kNested, negative).error().code,
            LoadErrc::kNegativeMass);
  LoadParams flat;
  flat.inertia = {1e-4, 1e-4, 3e-4};  // Izz > Ixx + Iyy
  EXPECT_EQ(PlatformLoad::create(kKinematics, kNested, flat).error().code, LoadErrc::kNotAnInertia);
  LoadParams nan;
  nan.gravity.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(PlatformLoad::create(kKinematics, kNested, nan).error().code, LoadErrc::kNonFinite);
}

}  // namespace
}  // namespace bytewrist::emu
