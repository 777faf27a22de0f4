#include "bytewrist/emu/platform_load.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace bytewrist::emu {
namespace kin = kinematics;

std::string LoadParams::describe() const {
  char text[320];
  std::snprintf(text, sizeof text,
                "mass %.3g kg, centre of mass (%.3g, %.3g, %.3g) m in the platform frame, inertia "
                "about the ball centre (%.3g, %.3g, %.3g) kg·m², gravity (%.3g, %.3g, %.3g) m/s² "
                "in the base frame",
                mass, centre_of_mass.x(), centre_of_mass.y(), centre_of_mass.z(), inertia.x(),
                inertia.y(), inertia.z(), gravity.x(), gravity.y(), gravity.z());
  return text;
}

std::string LoadError::message() const {
  switch (code) {
    case LoadErrc::kNonFinite:
      return "a load parameter is not a finite number";
    case LoadErrc::kNegativeMass:
      return "the load's mass is negative";
    case LoadErrc::kNotAnInertia:
      return "the load's moments of inertia are no rigid body's (each >= 0, none larger than the "
             "other two together)";
  }
  return "bad load parameters";
}

Expected<PlatformLoad, LoadError> PlatformLoad::create(const kin::Kinematics& kinematics,
                                                       const kin::ActuationMap& actuation,
                                                       const LoadParams& params) {
  if (!std::isfinite(params.mass) || !params.centre_of_mass.allFinite() ||
      !params.inertia.allFinite() || !params.gravity.allFinite()) {
    return unexpected(LoadError{LoadErrc::kNonFinite});
  }
  if (params.mass < 0) return unexpected(LoadError{LoadErrc::kNegativeMass});
  const Eigen::Vector3d& i = params.inertia;
  if (i.minCoeff() < 0 || i.x() > i.y() + i.z() || i.y() > i.x() + i.z() || i.z() > i.x() + i.y()) {
    return unexpected(LoadError{LoadErrc::kNotAnInertia});
  }
  return PlatformLoad(kinematics, actuation, params);
}

PlatformLoad::PlatformLoad(const kin::Kinematics& kinematics, const kin::ActuationMap& actuation,
                           const LoadParams& params)
    : kinematics_(kinematics), actuation_(actuation), params_(params) {
  for (int i = 0; i < 3; ++i) {
    theta_rate_per_motor_rate_.col(i) =
        actuation_.theta_rate_from_motor_velocity(Eigen::Vector3d::Unit(i));
  }
}

Expected<LoadTerms, kin::KinematicsError> PlatformLoad::at(
    const Eigen::Vector3d& q, const kin::FkSolution* near) const noexcept {
  if (!q.allFinite()) return unexpected(kin::KinematicsError{});
  const Eigen::Vector3d theta = actuation_.theta_from_motor(q);
  auto fk = near ? kinematics_.forward(theta, *near) : kinematics_.forward(theta);
  if (!fk && near) fk = kinematics_.forward(theta);  // a warm start too far away: cold
  if (!fk) return unexpected(fk.error());
  const auto omega_per_theta_rate = kinematics_.omega_jacobian(theta, fk->R);
  if (!omega_per_theta_rate) return unexpected(omega_per_theta_rate.error());

  LoadTerms terms;
  terms.fk = *fk;
  terms.jacobian = *omega_per_theta_rate * theta_rate_per_motor_rate_;
  const Eigen::Matrix3d& R = fk->R;
  terms.inertia_world = R * params_.inertia.asDiagonal() * R.transpose();
  terms.mass = terms.jacobian.transpose() * terms.inertia_world * terms.jacobian;
  const Eigen::Vector3d centre = R * params_.centre_of_mass;
  const Eigen::Vector3d weight = params_.mass * params_.gravity;
  terms.gravity_torque = terms.jacobian.transpose() * centre.cross(weight);
  terms.potential = -weight.dot(centre);
  if (!terms.mass.allFinite() || !terms.gravity_torque.allFinite()) {
    return unexpected(kin::KinematicsError{kin::KinematicsErrc::kSingular, -1, fk->conditioning});
  }
  return terms;
}

Eigen::Vector3d PlatformLoad::velocity_product(
    const LoadTerms& terms, const Eigen::Vector3d& q_dot,
    const Eigen::Vector3d& jacobian_rate_times_q_dot) noexcept {
  const Eigen::Vector3d omega = terms.jacobian * q_dot;
  const Eigen::Vector3d momentum = terms.inertia_world * omega;
  return terms.jacobian.transpose() *
         (terms.inertia_world * jacobian_rate_times_q_dot + omega.cross(momentum));
}

}  // namespace bytewrist::emu
