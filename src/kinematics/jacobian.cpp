// The analytic Jacobians (docs/kinematics.md §6). Differentiating a_i(theta_i) . v_i = 0
// gives, per leg, omega . (a_i x v_i) = theta_dot_i * z . (a_i x v_i), i.e. A omega = B theta_dot
// with A's rows (a_i x v_i)^T and B = diag(z . (a_i x v_i)) = diag(sin0 cos phi_i).
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/orientation.hpp"
#include "legs.hpp"

namespace bytewrist::kinematics {
namespace {

// |det A| (unit rows, so <= 1) below which omega is not determined by theta_dot.
constexpr double kSingularDeterminant = 1e-9;
// |B_ii| below which leg i cannot follow an angular velocity (cos phi_i ~ 0).
constexpr double kSingularLeg = 1e-9;
// |cos pitch| below which rpy rates are not determined by omega (gimbal lock of the RPY chart).
constexpr double kGimbalLock = 1e-9;

struct LegMatrices {
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
};

LegMatrices leg_matrices(double sin0, double cos0, const Eigen::Vector3d& theta,
                         const Eigen::Matrix3d& R) noexcept {
  LegMatrices m;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d n =
        legs::middle_axis(sin0, cos0, theta[i]).cross(R * legs::home_platform_direction(i));
    m.A.row(i) = n.transpose();
    m.b[i] = n.z();
  }
  return m;
}

Unexpected<KinematicsError> error(KinematicsErrc code, int leg = -1, double value = 0.0) noexcept {
  return unexpected(KinematicsError{code, leg, value});
}

Expected<Eigen::Matrix3d, KinematicsError> inverse_rpy_rate_matrix(
    const Eigen::Matrix3d& R) noexcept {
  const Eigen::Vector3d rpy = rpy_from_rotation(R);
  const double cos_pitch = std::cos(rpy[1]);
  if (!(std::abs(cos_pitch) >= kGimbalLock)) {
    return error(KinematicsErrc::kSingular, -1, std::abs(cos_pitch));
  }
  return Eigen::Matrix3d(omega_from_rpy_rate_matrix(rpy).inverse());
}

}  // namespace

Expected<Eigen::Matrix3d, KinematicsError> Kinematics::omega_jacobian(
    const Eigen::Vector3d& theta, const Eigen::Matrix3d& R) const noexcept {
  if (!theta.allFinite() || !R.allFinite()) return error(KinematicsErrc::kNonFiniteInput);
  const LegMatrices m = leg_matrices(sin0_, cos0_, theta, R);
  const double det = m.A.determinant();
  if (!(std::abs(det) >= kSingularDeterminant)) {
    return error(KinematicsErrc::kSingular, -1, std::abs(det));
  }
  return Eigen::Matrix3d(m.A.inverse() * m.b.asDiagonal());
}

Expected<Eigen::Matrix3d, KinematicsError> Kinematics::rpy_rate_jacobian(
    const Eigen::Vector3d& theta, const Eigen::Matrix3d& R) const noexcept {
  auto omega = omega_jacobian(theta, R);
  if (!omega) return omega;
  auto e_inverse = inverse_rpy_rate_matrix(R);
  if (!e_inverse) return e_inverse;
  return Eigen::Matrix3d(*e_inverse * *omega);
}

Expected<Eigen::Vector3d, KinematicsError> Kinematics::theta_rate_from_omega(
    const Eigen::Vector3d& theta, const Eigen::Matrix3d& R,
    const Eigen::Vector3d& omega) const noexcept {
  if (!theta.allFinite() || !R.allFinite() || !omega.allFinite()) {
    return error(KinematicsErrc::kNonFiniteInput);
  }
  const LegMatrices m = leg_matrices(sin0_, cos0_, theta, R);
  Eigen::Vector3d theta_rate;
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(m.b[i]) >= kSingularLeg)) {
      return error(KinematicsErrc::kSingular, i, std::abs(m.b[i]));
    }
    theta_rate[i] = m.A.row(i).dot(omega) / m.b[i];
  }
  return theta_rate;
}

Expected<Eigen::Vector3d, KinematicsError> Kinematics::theta_rate_from_rpy_rate(
    const Eigen::Vector3d& theta, const Eigen::Matrix3d& R,
    const Eigen::Vector3d& rpy_rate) const noexcept {
  if (!R.allFinite() || !rpy_rate.allFinite()) return error(KinematicsErrc::kNonFiniteInput);
  const Eigen::Vector3d omega = omega_from_rpy_rate_matrix(rpy_from_rotation(R)) * rpy_rate;
  return theta_rate_from_omega(theta, R, omega);
}

double Kinematics::conditioning(const Eigen::Vector3d& theta,
                                const Eigen::Matrix3d& R) const noexcept {
  if (!theta.allFinite() || !R.allFinite()) return 0.0;
  return legs::inverse_condition(leg_matrices(sin0_, cos0_, theta, R).A);
}

}  // namespace bytewrist::kinematics
