// What the control core needs of a wrist's configuration, and nothing else: the geometry, the
// actuation map's parts, each motor's model and gains, the workspace and the shaping limits. The
// config module builds it from the YAML file (config/controller_settings.hpp); the core never sees
// the daemon's socket, recorder or loop settings.
#pragma once

#include <array>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/control/shaping.hpp"
#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/geometry.hpp"
#include "bytewrist/kinematics/geometry_validation.hpp"

namespace bytewrist::control {

struct MotorSettings {
  std::string model = "RS05";  // RobStride model name: its encodable ranges bound every command
  double kp = 0.0;             // operation-control gains (N·m/rad, N·m·s/rad)
  double kd = 0.0;
};

struct ControllerSettings {
  kinematics::Geometry geometry{};
  double geometry_tolerance = kinematics::kDefaultGeometryTolerance;
  kinematics::ActuationMatrix actuation{{{1, 0, 0}, {-1, 1, 0}, {0, -1, 1}}};  // dq = M dtheta
  std::array<int, 3> directions{1, 1, 1};
  std::array<double, 3> zero_offsets{};
  std::array<MotorSettings, 3> motors{};
  double workspace_radius = 0.7;
  double workspace_margin = 0.02;
  double yaw_limit = 6.283185;  // |yaw| <= yaw_limit (rad)
  ShapingLimits limits{3.0, 40.0};
  bool velocity_feedforward = true;
};

// The motor <-> theta map the settings describe (matrix, directions, zero offsets).
inline Expected<kinematics::ActuationMap, kinematics::ActuationError> actuation_of(
    const ControllerSettings& settings) {
  return kinematics::ActuationMap::create(settings.actuation, settings.directions,
                                          settings.zero_offsets);
}

}  // namespace bytewrist::control
