#include "bytewrist/control/shaping.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bytewrist::control {

std::string SetpointError::message() const {
  static constexpr const char* kAxes[] = {"roll", "pitch", "yaw"};
  const std::string axis_name = axis >= 0 && axis < 3 ? kAxes[axis] : "setpoint";
  return "refused: " + axis_name + " is not a finite number";
}

Expected<ClampedSetpoint, SetpointError> clamp_setpoint(const kinematics::Workspace& workspace,
                                                        const Eigen::Vector3d& rpy) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(rpy[i])) return unexpected(SetpointError{SetpointErrc::kNonFinite, i});
  }
  const auto projected = workspace.project(rpy);
  if (!projected) return unexpected(SetpointError{SetpointErrc::kNonFinite, -1});
  ClampedSetpoint out;
  out.rpy = *projected;
  out.clamped = out.rpy[0] != rpy[0] || out.rpy[1] != rpy[1];
  return out;
}

Eigen::Vector3d SetpointShaper::stopping_pose() const noexcept {
  const double speed = rate_.norm();
  if (speed == 0.0 || !(limits_.max_acceleration > 0.0)) return pose_;
  // Braking at the full acceleration limit covers speed^2 / (2 a) along the current direction.
  return pose_ + rate_ * (speed / (2.0 * limits_.max_acceleration));
}

void SetpointShaper::reset(const Eigen::Vector3d& rpy) noexcept {
  pose_ = rpy;
  rate_.setZero();
}

const Eigen::Vector3d& SetpointShaper::step(const Eigen::Vector3d& target, double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt) || !target.allFinite()) return pose_;
  Eigen::Vector3d error = target - pose_;
  error[2] = std::remainder(error[2], 2.0 * std::numbers::pi);  // the short way round
  const double distance = error.norm();
  const double a_max = limits_.max_acceleration;
  const double dv_max = a_max * dt;

  if (distance <= dv_max * dt && rate_.norm() <= dv_max) {
    // Within one step of rest at the target: arrive (a velocity change of at most a_max·dt).
    pose_ += error;
    rate_.setZero();
    return pose_;
  }
  // The fastest speed from which the limiter can still stop at the target, capped by the rate limit
  // and by the distance it may cover in this step.
  const double speed =
      std::min({limits_.max_velocity, std::sqrt(2.0 * a_max * distance), distance / dt});
  const Eigen::Vector3d wanted =
      distance > 0.0 ? Eigen::Vector3d(error * (speed / distance)) : Eigen::Vector3d::Zero();
  Eigen::Vector3d change = wanted - rate_;
  const double change_norm = change.norm();
  if (change_norm > dv_max) change *= dv_max / change_norm;
  rate_ += change;
  pose_ += rate_ * dt;
  return pose_;
}

}  // namespace bytewrist::control
