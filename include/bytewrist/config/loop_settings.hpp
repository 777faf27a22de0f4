// What the control loop needs of a validated configuration, built once here beside
// controller_settings(): its period, the motors on the bus as the link addresses and decodes them,
// the supervisor's fault limits and timing.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <utility>

#include "bytewrist/config/config.hpp"
#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/control/fault_policy.hpp"
#include "bytewrist/control/supervisor.hpp"
#include "bytewrist/robstride/drive_setup.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::config {

// A duration from a validated number of seconds.
inline std::chrono::nanoseconds duration_of(double seconds) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(seconds * 1e9));
}

// What start-up and every enable write to motor `i` and read back (a validated config).
inline robstride::DriveSetup drive_setup_of(const Config& config, std::size_t i) {
  const MotorConfig& motor = config.motors[i];
  const double peak = robstride::find_model(motor.model)->torque;
  return robstride::drive_setup(
      robstride::can_timeout_ticks(config.timeouts.motor_can_timeout),
      static_cast<float>(motor.limit_torque > 0 ? motor.limit_torque : peak));
}

// The motors as the loop's link to them sees them.
struct LinkSettings {
  robstride::HostId host = 0;
  std::array<robstride::BusMotor, 3> motors{};
  // Each motor's multi-turn travel on this wrist (motor_travel()).
  std::array<std::pair<double, double>, 3> travel{};
  std::array<robstride::DriveSetup, 3> setup{};  // drive_setup_of()
  // How old a report can be when it is read (older, the motor is silent).
  std::chrono::nanoseconds report_age{0};
};

struct LoopSettings {
  double rate_hz = 0.0;
  std::chrono::nanoseconds period{0};
  std::chrono::nanoseconds setpoint_stale{0};
  LinkSettings link;
  control::FaultLimits faults;
  control::SupervisorTiming timing;
};

inline LoopSettings loop_settings(const Config& config) {
  LoopSettings s;
  s.rate_hz = config.loop.rate_hz;
  s.period = duration_of(1.0 / config.loop.rate_hz);
  s.setpoint_stale = duration_of(config.timeouts.setpoint_stale);
  s.link.host = static_cast<robstride::HostId>(config.can.host_id);
  for (std::size_t i = 0; i < 3; ++i) {
    s.link.motors[i].id = static_cast<robstride::MotorId>(config.motors[i].id);
    s.link.motors[i].ranges = *robstride::find_model(config.motors[i].model);
    s.link.travel[i] = motor_travel(config, i);
    s.link.setup[i] = drive_setup_of(config, i);
    s.timing.zero_stored[i] = config.motors[i].zero_stored;
  }
  s.link.report_age = duration_of(config.timeouts.feedback);
  s.faults.feedback_timeout = duration_of(config.timeouts.feedback);
  // In a row: as many cycles as the feedback timeout spans (at least 3); in the window of the last
  // 64 commands: more than half (losing most replies; an occasional stall of a slow host is not).
  s.faults.max_misses_in_a_row = std::max<std::uint32_t>(
      3, static_cast<std::uint32_t>(config.timeouts.feedback * config.loop.rate_hz));
  s.faults.max_recent_misses = 32;
  s.faults.following_window = config.limits.following_window;
  s.faults.following_time = duration_of(config.limits.following_time);
  s.faults.temperature_warning = config.limits.temperature_warning;
  s.faults.temperature_fault = config.limits.temperature_fault;
  s.timing.enable_timeout = duration_of(config.timeouts.startup);
  s.timing.motor_can_timeout = duration_of(config.timeouts.motor_can_timeout);
  s.timing.disable_damping = duration_of(config.timeouts.disable_damping);
  return s;
}

}  // namespace bytewrist::config
