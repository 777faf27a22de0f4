// The explicit theta <-> motor mapping (nested stages by default), for positions, velocities and
// torques.
#include "bytewrist/kinematics/actuation.hpp"

#include <Eigen/LU>
#include <cmath>

#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::kinematics {
namespace {

// M must be well enough conditioned that M^-1 is meaningful: |det| relative to the row norms.
constexpr double kMinRelativeDeterminant = 1e-9;

}  // namespace

Expected<ActuationMap, ActuationError> ActuationMap::create(
    const ActuationMatrix& matrix, const std::array<int, 3>& direction,
    const std::array<double, 3>& zero_offset) {
  return create(matrix, direction, zero_offset, home_theta());
}

Expected<ActuationMap, ActuationError> ActuationMap::create(
    const ActuationMatrix& matrix, const std::array<int, 3>& direction,
    const std::array<double, 3>& zero_offset, const Eigen::Vector3d& theta_home) {
  ActuationMap map;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) map.m_(i, j) = matrix[i][j];
    if (direction[i] != 1 && direction[i] != -1) {
      return unexpected(ActuationError{ActuationErrc::kBadDirection, i});
    }
    if (!std::isfinite(zero_offset[i])) {
      return unexpected(ActuationError{ActuationErrc::kNonFinite, i});
    }
    map.direction_[i] = direction[i];
    map.offset_[i] = zero_offset[i];
  }
  if (!map.m_.allFinite() || !theta_home.allFinite()) {
    return unexpected(ActuationError{ActuationErrc::kNonFinite});
  }
  const double scale = map.m_.rowwise().norm().prod();
  if (!(scale > 0.0) || !(std::abs(map.m_.determinant()) >= kMinRelativeDeterminant * scale)) {
    return unexpected(ActuationError{ActuationErrc::kNotInvertible});
  }
  map.m_inv_ = map.m_.inverse();
  map.theta_home_ = theta_home;
  return map;
}

ActuationMap ActuationMap::nested() noexcept {
  ActuationMap map;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) map.m_(i, j) = kNestedActuation[i][j];
  }
  map.m_inv_ = map.m_.inverse();
  map.direction_.setOnes();
  map.offset_.setZero();
  map.theta_home_ = home_theta();
  return map;
}

Eigen::Vector3d ActuationMap::motor_from_theta(const Eigen::Vector3d& theta) const noexcept {
  return offset_ + direction_.cwiseProduct(m_ * (theta - theta_home_));
}

Eigen::Vector3d ActuationMap::theta_from_motor(const Eigen::Vector3d& motor) const noexcept {
  // dir is +-1, so it is its own inverse.
  return theta_home_ + m_inv_ * direction_.cwiseProduct(motor - offset_);
}

Eigen::Vector3d ActuationMap::motor_velocity_from_theta_rate(
    const Eigen::Vector3d& theta_rate) const noexcept {
  return direction_.cwiseProduct(m_ * theta_rate);
}

Eigen::Vector3d ActuationMap::theta_rate_from_motor_velocity(
    const Eigen::Vector3d& motor_velocity) const noexcept {
  return m_inv_ * direction_.cwiseProduct(motor_velocity);
}

Eigen::Vector3d ActuationMap::theta_torque_from_motor_torque(
    const Eigen::Vector3d& motor_torque) const noexcept {
  return m_.transpose() * direction_.cwiseProduct(motor_torque);
}

Eigen::Vector3d ActuationMap::motor_torque_from_theta_torque(
    const Eigen::Vector3d& theta_torque) const noexcept {
  return direction_.cwiseProduct(m_inv_.transpose() * theta_torque);
}

}  // namespace bytewrist::kinematics
