// Start-up of the motors, fail closed (runs before the loop, not real-time): for each configured
// motor in stage order, find it (type 0 device-ID request), check that it answers in the private
// protocol and read its run_mode (type 17), stop it (type 4), write run_mode = 0 (operation
// control) while stopped and its canTimeout (0x7028, 50 µs units) so that a dead daemon stops it,
// and take its measured position from the status reply. Then FK of the measured pose and the
// plausibility check (inside the workspace, FK converges on the home branch, away from a
// singularity). Any failure is a StartupError that names the motor and the step.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/control/controller.hpp"

namespace bytewrist::daemon {

struct StartupError {
  std::string message;
};

struct StartedMotor {
  int id = 0;
  int run_mode_before = 0;  // what the motor was in before we set operation control
  double position = 0.0;    // measured (rad)
};

struct StartupReport {
  std::array<StartedMotor, 3> motors{};
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // measured pose
};

// canTimeout ticks (50 µs each) for a timeout in seconds, at least 1 (0 would disable it).
std::uint32_t can_timeout_ticks(double seconds);

Expected<StartupReport, StartupError> start_up_motors(can::CanBus& bus,
                                                      const config::Config& config,
                                                      control::Controller& controller);

}  // namespace bytewrist::daemon
