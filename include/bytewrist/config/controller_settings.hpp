// The control core's settings from a validated configuration, and the actuation map it describes:
// one builder each for the daemon's controller, bytewristctl and the vcan tests' bus check (inline:
// the pure control core links the kinematics module, not the YAML loader).
#pragma once

#include "bytewrist/base/expected.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/control/settings.hpp"

namespace bytewrist::config {

inline control::ControllerSettings controller_settings(const Config& config) {
  control::ControllerSettings settings;
  settings.geometry = config.geometry;
  settings.geometry_tolerance = config.geometry_tolerance;
  settings.actuation = config.actuation;
  for (int i = 0; i < 3; ++i) {
    const MotorConfig& motor = config.motors[i];
    settings.directions[i] = motor.direction;
    settings.zero_offsets[i] = motor.zero_offset;
    settings.motors[i] = {motor.model, motor.kp, motor.kd};
  }
  settings.workspace_radius = config.workspace.radius;
  settings.workspace_margin = config.workspace.margin;
  settings.yaw_limit = config.workspace.yaw_limit;
  settings.limits = {config.limits.max_velocity, config.limits.max_acceleration,
                     config.workspace.yaw_limit};
  settings.velocity_feedforward = config.control.velocity_feedforward;
  return settings;
}

inline Expected<kinematics::ActuationMap, kinematics::ActuationError> actuation_of(
    const Config& config) {
  return control::actuation_of(controller_settings(config));
}

}  // namespace bytewrist::config
