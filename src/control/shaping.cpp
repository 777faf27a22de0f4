#include "bytewrist/control/shaping.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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
  out.clamped = out.rpy != rpy;
  return out;
}

Expected<ClampedSetpoint, SetpointError> clamp_setpoint_from(const kinematics::Workspace& workspace,
                                                             const Eigen::Vector3d& rpy,
                                                             double current_yaw) noexcept {
  if (!std::isfinite(rpy[2])) return unexpected(SetpointError{SetpointErrc::kNonFinite, 2});
  Eigen::Vector3d reached = rpy;
  if (std::isfinite(current_yaw)) {
    reached[2] = current_yaw + std::remainder(rpy[2] - current_yaw, 2.0 * std::numbers::pi);
  }
  auto out = clamp_setpoint(workspace, reached);
  if (out) out->clamped = out->clamped || out->rpy[2] != reached[2];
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
  step_rate_.setZero();
}

const Eigen::Vector3d& SetpointShaper::step(const Eigen::Vector3d& target,
                                            const Eigen::Vector3d& target_rate,
                                            double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt) || !target.allFinite() || !target_rate.allFinite()) {
    return pose_;
  }
  Eigen::Vector3d to_target = target - pose_;
  to_target[2] = std::remainder(to_target[2], 2.0 * std::numbers::pi);  // the short way round
  Eigen::Vector3d goal_rate = target_rate;
  const double yaw_goal = pose_[2] + to_target[2];
  const double yaw_within = std::clamp(yaw_goal, -limits_.yaw_limit, limits_.yaw_limit);
  if (yaw_within != yaw_goal) {
    to_target[2] = yaw_within - pose_[2];  // at the yaw limit the target stops there
    goal_rate[2] = 0.0;
  }
  // Where the target is against a pose that would move with it for this step.
  const Eigen::Vector3d error = to_target - goal_rate * dt;
  const double distance = error.norm();
  const double a_max = limits_.max_acceleration;
  const double dv_max = a_max * dt;

  if (distance <= dv_max * dt && (to_target / dt - step_rate_).norm() <= dv_max &&
      goal_rate.norm() <= limits_.max_velocity && to_target.norm() <= limits_.max_velocity * dt) {
    // On the target within the limits: follow it exactly, a step whose speed differs from the
    // last step's by at most a_max·dt.
    pose_ += to_target;
    rate_ = goal_rate;
    step_rate_ = to_target / dt;
    lag_ = 0.0;
    return pose_;
  }
  // The fastest approach to the target from which the limiter, changing its rate by a_max·dt a
  // step, still comes to the target's speed at it (the discrete form of sqrt(2·a·d), which would
  // overshoot by a step's braking), capped by the distance it may cover in this step; then the
  // rate and acceleration limits.
  const double braking = dv_max * (std::sqrt(0.25 + 2.0 * distance / (dv_max * dt)) - 0.5);
  const double closing = std::min(braking, distance / dt);
  Eigen::Vector3d wanted = goal_rate;
  if (distance > 0.0) wanted += error * (closing / distance);
  const double speed = wanted.norm();
  if (speed > limits_.max_velocity) wanted *= limits_.max_velocity / speed;
  // From the pose's own last speed: after a step that followed a moving target that is not rate_.
  Eigen::Vector3d change = wanted - step_rate_;
  const double change_norm = change.norm();
  if (change_norm > dv_max) change *= dv_max / change_norm;
  rate_ = step_rate_ + change;
  step_rate_ = rate_;
  pose_ += rate_ * dt;
  Eigen::Vector3d behind = target - pose_;
  behind[2] = std::remainder(behind[2], 2.0 * std::numbers::pi);
  lag_ = std::max(behind.norm(), std::numeric_limits<double>::min());
  return pose_;
}

}  // namespace bytewrist::control
