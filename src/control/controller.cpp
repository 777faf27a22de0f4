#include "bytewrist/control/controller.hpp"

#include <algorithm>
#include <cmath>

#include "bytewrist/kinematics/orientation.hpp"

namespace bytewrist::control {

std::string CycleError::message() const {
  const std::string which = motor >= 0 ? " (motor " + std::to_string(motor + 1) + ")" : "";
  switch (code) {
    case CycleErrc::kIkFailed:
      return "no IK solution for the shaped pose: " + kinematics.message();
    case CycleErrc::kFeedForward:
      return "velocity feed-forward failed: " + kinematics.message();
    case CycleErrc::kNonFinite:
      return "guard: a command is not finite" + which;
    case CycleErrc::kOutsideLimit:
      return "guard: the commanded tilt is outside the workspace limit";
    case CycleErrc::kMotorOutOfRange:
      return "guard: a motor position is beyond the model's encodable range" + which;
  }
  return "cycle error";
}

std::string PlausibilityError::message() const {
  switch (code) {
    case PlausibilityErrc::kNoSolution:
      return "the measured motor positions give no pose: " + kinematics.message();
    case PlausibilityErrc::kOutsideWorkspace:
      return "the measured pose is outside the workspace limit (tilt " + std::to_string(value) +
             " rad)";
    case PlausibilityErrc::kNearSingularity:
      return "the measured pose is too close to a singularity (1/cond " + std::to_string(value) +
             ")";
  }
  return "implausible measured pose";
}

std::string ControllerSetupError::message() const {
  switch (code) {
    case ControllerSetupErrc::kGeometry:
      return geometry.message();
    case ControllerSetupErrc::kUnknownModel:
      return "motors[" + std::to_string(motor) +
             "].model: " + std::string(robstride::UnknownModel{}.message());
    case ControllerSetupErrc::kActuation:
      return actuation.message();
    case ControllerSetupErrc::kWorkspace:
      return workspace.message();
  }
  return "controller setup failed";
}

Expected<Controller, ControllerSetupError> Controller::create(const ControllerSettings& settings) {
  ControllerSetupError error;
  auto kinematics = kinematics::Kinematics::create(settings.geometry, settings.geometry_tolerance);
  if (!kinematics) {
    error.geometry = kinematics.error();
    return unexpected(std::move(error));
  }
  std::array<robstride::ModelRanges, 3> ranges{};
  for (int i = 0; i < 3; ++i) {
    auto model = robstride::find_model(settings.motors[i].model);
    if (!model)
      return unexpected(
          ControllerSetupError{.code = ControllerSetupErrc::kUnknownModel, .motor = i});
    ranges[i] = *model;
  }
  auto actuation = actuation_of(settings);
  if (!actuation) {
    error.code = ControllerSetupErrc::kActuation;
    error.actuation = actuation.error();
    return unexpected(std::move(error));
  }
  auto workspace = kinematics::Workspace::create(settings.workspace_radius,
                                                 settings.workspace_margin, settings.yaw_limit);
  if (!workspace) {
    error.code = ControllerSetupErrc::kWorkspace;
    error.workspace = workspace.error();
    return unexpected(std::move(error));
  }
  return Controller(settings, *kinematics, *actuation, *workspace, ranges);
}

Controller::Controller(const ControllerSettings& settings, kinematics::Kinematics kinematics,
                       kinematics::ActuationMap actuation, kinematics::Workspace workspace,
                       std::array<robstride::ModelRanges, 3> ranges)
    : motors_(settings.motors),
      kinematics_(std::move(kinematics)),
      actuation_(std::move(actuation)),
      workspace_(workspace),
      ranges_(ranges),
      velocity_feedforward_(settings.velocity_feedforward),
      shaper_(settings.limits),
      mix_tilt_limit_(workspace_.radius()) {}

Expected<MeasuredPose, PlausibilityError> Controller::measure(
    const Eigen::Vector3d& motor_positions) noexcept {
  MeasuredPose pose;
  pose.motor = motor_positions;
  pose.theta = actuation_.theta_from_motor(motor_positions);
  auto fk =
      measured_ ? kinematics_.forward(pose.theta, measured_->fk) : kinematics_.forward(pose.theta);
  if (!fk && measured_) fk = kinematics_.forward(pose.theta);
  if (!fk) return unexpected(PlausibilityError{PlausibilityErrc::kNoSolution, fk.error(), 0.0});
  pose.fk = *fk;
  const double tilt = std::hypot(pose.fk.rpy[0], pose.fk.rpy[1]);
  if (tilt >= workspace_.radius() + kMeasuredTiltTolerance) {
    return unexpected(PlausibilityError{PlausibilityErrc::kOutsideWorkspace, {}, tilt});
  }
  if (pose.fk.conditioning < kMinConditioning) {
    return unexpected(
        PlausibilityError{PlausibilityErrc::kNearSingularity, {}, pose.fk.conditioning});
  }
  measured_ = pose;
  return pose;
}

bool Controller::start_from_measured() noexcept {
  if (!measured_) return false;
  shaper_.reset(measured_->fk.rpy);
  theta_ref_ = measured_->theta;
  bus_ = measured_->motor;  // enabled, the drives hold where they are
  bus_pose_ = measured_->fk;
  mix_tilt_limit_ = recovery_bound(measured_->fk);
  last_.reset();
  return true;
}

Expected<CycleCommand, CycleError> Controller::step(const Eigen::Vector3d& target,
                                                    const Eigen::Vector3d& target_rate,
                                                    double dt) noexcept {
  const auto clamped = clamp_setpoint(workspace_, target);
  const Eigen::Vector3d goal = clamped ? clamped->rpy : shaper_.pose();
  Eigen::Vector3d goal_rate = clamped ? target_rate : Eigen::Vector3d::Zero();
  if (clamped && clamped->clamped) {
    // On the limit a target moves along it at most: no rate outwards.
    const Eigen::Vector2d out = clamped->rpy.head<2>().normalized();
    const double outwards = out.dot(goal_rate.head<2>());
    if (outwards > 0.0) goal_rate.head<2>() -= outwards * out;
  }
  const Eigen::Vector3d shaped = shaper_.step(goal, goal_rate, dt);

  CycleCommand out;
  // The shaper moves in straight lines between points of the disk, but with the acceleration
  // limit a turning path may bow outwards: project the shaped pose too.
  const auto inside = workspace_.project(shaped);
  if (!inside) return unexpected(CycleError{CycleErrc::kNonFinite, -1, {}});
  out.rpy = *inside;
  out.rpy_rate = shaper_.rate();

  const auto ik = kinematics_.inverse(out.rpy, theta_ref_);
  if (!ik) return unexpected(CycleError{CycleErrc::kIkFailed, -1, ik.error()});
  out.theta = ik->theta;
  const auto theta_rate = kinematics_.theta_rate_from_rpy_rate(
      out.theta, kinematics::rotation_from_rpy(out.rpy), out.rpy_rate);
  if (!theta_rate) return unexpected(CycleError{CycleErrc::kFeedForward, -1, theta_rate.error()});

  const Eigen::Vector3d motor = actuation_.motor_from_theta(out.theta);
  const Eigen::Vector3d motor_velocity = actuation_.motor_velocity_from_theta_rate(*theta_rate);
  for (int i = 0; i < 3; ++i) {
    robstride::OperationCommand& c = out.motors[i];
    c.position = motor[i];
    // Feed-forward only: saturating it at the model's range is safe, the position decides.
    c.velocity = velocity_feedforward_
                     ? std::clamp(motor_velocity[i], -ranges_[i].velocity, ranges_[i].velocity)
                     : 0.0;  // control.velocity_feedforward off: the position term alone
    c.kp = motors_[i].kp;
    c.kd = motors_[i].kd;
    c.torque = 0.0;
  }
  if (auto ok = guard(out); !ok) return unexpected(ok.error());
  keep_every_bus_mix_inside(out);
  theta_ref_ = out.theta;
  last_ = out;
  return out;
}

void Controller::sent(const std::array<bool, 3>& motors) noexcept {
  if (!last_) return;
  for (int i = 0; i < 3; ++i) {
    if (motors[i]) bus_[i] = last_->motors[i].position;
  }
  // The pose on the bus: the warm start for the next step's mixes, which lie within a step of it.
  const Eigen::Vector3d theta = actuation_.theta_from_motor(bus_);
  auto fk = bus_pose_ ? kinematics_.forward(theta, *bus_pose_) : kinematics_.forward(theta);
  if (fk) {
    bus_pose_ = *fk;
    // Only ever lowered: a bus that is a mix (a partial send) cannot carry the bound outwards.
    mix_tilt_limit_ = std::min(mix_tilt_limit_, recovery_bound(*fk));
  } else {
    bus_pose_.reset();
  }
}

bool Controller::inside(const Eigen::Vector3d& motors, double tilt_limit) const noexcept {
  const Eigen::Vector3d theta = actuation_.theta_from_motor(motors);
  auto fk = bus_pose_ ? kinematics_.forward(theta, *bus_pose_) : kinematics_.forward(theta);
  if (!fk && bus_pose_) fk = kinematics_.forward(theta);
  // A mix without a pose is no pose inside the limit. The tilt only: a mix is momentary, and the
  // yaw range is kept by the commands themselves (a mix at the limit may be a hair beyond it).
  if (!fk) return false;
  const double roll = fk->rpy[0], pitch = fk->rpy[1];
  return roll * roll + pitch * pitch < tilt_limit * tilt_limit;
}

double Controller::recovery_bound(const kinematics::FkSolution& bus_pose) const noexcept {
  const double radius = workspace_.radius();
  const double bus_tilt = std::hypot(bus_pose.rpy[0], bus_pose.rpy[1]);
  // Enabled past the limit (start-up accepts kMeasuredTiltTolerance beyond it: gravity may have
  // tilted a limp wrist there): no mix can be inside, and holding would keep it out there.
  return bus_tilt < radius ? radius : bus_tilt + kRecoveryTiltStep;
}

bool Controller::every_mix_inside(const Eigen::Vector3d& motors, double tilt_limit) const noexcept {
  // Bit i of `mix`: motor i has the new position. 0 (all on the bus) is where the drives are; 7 is
  // the command itself, already guarded.
  for (int mix = 1; mix < 7; ++mix) {
    Eigen::Vector3d mixed = bus_;
    for (int i = 0; i < 3; ++i) {
      if (mix & (1 << i)) mixed[i] = motors[i];
    }
    if (!inside(mixed, tilt_limit)) return false;
  }
  return true;
}

void Controller::keep_every_bus_mix_inside(CycleCommand& command) noexcept {
  const Eigen::Vector3d wanted(command.motors[0].position, command.motors[1].position,
                               command.motors[2].position);
  const double limit = mix_tilt_limit_;
  if (every_mix_inside(wanted, limit)) return;
  ++steps_shortened_;
  // The largest fraction of the step (to 1/64) whose every mix, and itself, is inside; 0 holds.
  double safe = 0.0, unsafe = 1.0;
  for (int i = 0; i < 6; ++i) {
    const double half = 0.5 * (safe + unsafe);
    const Eigen::Vector3d motors = bus_ + half * (wanted - bus_);
    (inside(motors, limit) && every_mix_inside(motors, limit) ? safe : unsafe) = half;
  }
  const Eigen::Vector3d motors = bus_ + safe * (wanted - bus_);
  for (int i = 0; i < 3; ++i) {
    command.motors[i].position = motors[i];
    command.motors[i].velocity *= safe;
  }
  command.theta = actuation_.theta_from_motor(motors);
  const auto fk = bus_pose_ ? kinematics_.forward(command.theta, *bus_pose_)
                            : kinematics_.forward(command.theta);
  if (fk) command.rpy = fk->rpy;
}

Status<CycleError> Controller::guard(const CycleCommand& command) const noexcept {
  if (!command.rpy.allFinite() || !command.theta.allFinite()) {
    return unexpected(CycleError{CycleErrc::kNonFinite, -1, {}});
  }
  if (!workspace_.contains(command.rpy)) {
    return unexpected(CycleError{CycleErrc::kOutsideLimit, -1, {}});
  }
  for (int i = 0; i < 3; ++i) {
    const robstride::OperationCommand& c = command.motors[i];
    if (!std::isfinite(c.position) || !std::isfinite(c.velocity) || !std::isfinite(c.kp) ||
        !std::isfinite(c.kd)) {
      return unexpected(CycleError{CycleErrc::kNonFinite, i, {}});
    }
    if (std::abs(c.position) > ranges_[i].position) {
      return unexpected(CycleError{CycleErrc::kMotorOutOfRange, i, {}});
    }
  }
  return Ok{};
}

std::array<robstride::OperationCommand, 3> Controller::damping_command() const noexcept {
  std::array<robstride::OperationCommand, 3> out{};
  for (int i = 0; i < 3; ++i) {
    out[i].position = last_ ? last_->motors[i].position : (measured_ ? measured_->motor[i] : 0.0);
    out[i].velocity = 0.0;
    out[i].kp = 0.0;
    out[i].kd = motors_[i].kd;
    out[i].torque = 0.0;
  }
  return out;
}

}  // namespace bytewrist::control
