// What the real-time loop publishes each cycle (a seqlock carries it to the socket thread, the
// systemd watchdog and the shutdown path). Plain data only, so it copies bytewise.
#pragma once

#include <array>
#include <cstdint>

#include "bytewrist/base/time.hpp"
#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/control/fault_policy.hpp"

namespace bytewrist::loop {

struct MotorSnapshot {
  int id = 0;
  bool seen = false;
  robstride::MotorMode mode = robstride::MotorMode::reset;
  std::uint8_t status_faults = 0;
  std::uint32_t fault_word = 0;
  double position = 0, velocity = 0, torque = 0, temperature = 0;
  double age_ms = -1.0;  // since the newest status frame; -1 = never heard
  std::uint64_t reply_misses = 0;
};

struct LoopTiming {
  double rate_hz = 0.0;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t skipped_deadlines = 0;
  double period_mean_us = 0, period_p99_us = 0, period_max_us = 0;
  double wake_late_max_us = 0;  // worst wake-up latency after a deadline
};

struct LoopSnapshot {
  MonotonicTime stamp{};        // the time of the cycle that wrote it
  std::uint64_t heartbeat = 0;  // cycles run; the watchdog checks that it moves
  control::DaemonState state = control::DaemonState::starting;
  bool fault_latched = false;
  control::FaultReason fault{};
  bool measured_valid = false;
  std::array<double, 3> rpy_meas{}, theta_meas{};
  std::array<double, 3> rpy_cmd{};     // shaped command (the measured pose while not enabled)
  std::array<double, 3> rpy_target{};  // clamped setpoint the shaper heads for
  bool setpoint_seen = false;
  bool setpoint_stale = false;
  double setpoint_age_ms = -1.0;
  std::array<MotorSnapshot, 3> motors{};
  LoopTiming loop{};
  std::uint8_t bus_state = 0;  // can::BusState
  std::uint64_t tx = 0, rx = 0, tx_dropped = 0, error_frames = 0, unexpected_frames = 0;
};

}  // namespace bytewrist::loop
