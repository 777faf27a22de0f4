// The control core's settings from a validated configuration, and the actuation map it describes:
// one builder each for the daemon's controller, bytewristctl and the vcan tests' bus check (inline:
// the pure control core links the kinematics module, not the YAML loader).
#pragma once

#include <utility>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/control/gain_bounds.hpp"
#include "bytewrist/control/settings.hpp"
#include "bytewrist/robstride/models.hpp"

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

// The bounds of each motor's gains at run time: control.tuning_factor of its configured ones,
// within its model's range (a validated config names known models).
inline std::array<control::GainBounds, 3> gain_bounds(const Config& config) {
  std::array<control::GainBounds, 3> bounds{};
  for (std::size_t i = 0; i < 3; ++i) {
    const MotorConfig& motor = config.motors[i];
    const auto model = robstride::find_model(motor.model);
    const double kp_max = model ? model->kp_max : motor.kp,
                 kd_max = model ? model->kd_max : motor.kd;
    bounds[i] =
        control::gain_bounds(motor.kp, motor.kd, config.control.tuning_factor, kp_max, kd_max);
  }
  return bounds;
}

// How far motor i turns per radian of yaw: a yaw turns every linkage alike, so its actuation row's
// sum, with its direction.
inline double yaw_share(const Config& config, std::size_t i) {
  const auto& row = config.actuation[i];
  return config.motors[i].direction * (row[0] + row[1] + row[2]);
}

// The multi-turn positions motor i can be at, from its zero: the yaw range's share and the tilt's
// (at most 1.7 rad at the workspace's edge, 2 kept). Where this fits in one period of the position
// field, a wrapped report names one position only.
inline std::pair<double, double> motor_travel(const Config& config, std::size_t i) {
  constexpr double kTiltShare = 2.0;
  const double half = std::abs(yaw_share(config, i)) * config.workspace.yaw_limit + kTiltShare;
  return {config.motors[i].zero_offset - half, config.motors[i].zero_offset + half};
}

inline Expected<kinematics::ActuationMap, kinematics::ActuationError> actuation_of(
    const Config& config) {
  return control::actuation_of(controller_settings(config));
}

}  // namespace bytewrist::config
