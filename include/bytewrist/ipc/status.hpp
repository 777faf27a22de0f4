// The daemon's state as the socket shows it: a plain, trivially copyable struct that the control
// loop fills each cycle (no heap, so it can cross threads through a seqlock) and the IPC thread
// turns into the status object of docs/protocol.md. Names of states, modes and faults are views
// of static strings; the one free-text field, the latched fault reason, is a fixed buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

namespace bytewrist::ipc {

inline constexpr std::size_t kMaxMotorFaults = 16;
inline constexpr std::size_t kMaxFaultReason = 160;

struct MotorStatus {
  int id = 0;
  std::string_view mode = "unknown";  // "reset" | "cali" | "run"; "unknown" before any feedback
  double position = 0.0;              // rad, as the motor reports it
  double velocity = 0.0;              // rad/s
  double torque = 0.0;                // N·m
  double temperature = 0.0;           // °C
  std::array<std::string_view, kMaxMotorFaults> faults{};  // names of the fault bits set
  std::size_t fault_count = 0;
  double age_ms = -1.0;  // since its last feedback frame; negative = none yet (JSON null)
};

struct LoopStatus {
  double rate_hz = 0.0;  // configured rate
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;  // cycles that started past their deadline
  double period_mean_us = 0.0;
  double period_p99_us = 0.0;
  double period_max_us = 0.0;
  double wake_latency_max_us = 0.0;  // how late the loop woke after its deadline, worst case
  bool realtime = false;             // SCHED_FIFO was granted
};

struct BusStatus {
  std::string_view state = "unknown";  // "active", "warning", "passive", "bus_off", "down"
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_errors = 0;     // sends that failed
  std::uint64_t error_frames = 0;  // CAN error frames seen
  std::uint64_t reply_misses = 0;  // commands whose feedback never came
};

struct StatusSnapshot {
  double time_s = 0.0;                  // monotonic clock at the cycle that filled it
  std::string_view state = "starting";  // the daemon state (daemon_state.hpp names)
  std::array<double, 3> rpy_target{};   // the newest setpoint after clamping (rad)
  std::array<double, 3> rpy_cmd{};      // the shaped pose commanded this cycle (rad)
  std::array<double, 3> rpy_meas{};     // FK of the measured motor positions (rad)
  std::array<double, 3> theta_meas{};   // measured driving-linkage angles (rad)
  std::array<MotorStatus, 3> motors{};
  bool fault_latched = false;
  std::array<char, kMaxFaultReason> fault_reason{};  // NUL-terminated; set with set_fault_reason()
  LoopStatus loop;
  bool setpoint_stale = false;
  double setpoint_age_ms = -1.0;  // negative = no setpoint received yet (JSON null)
  BusStatus bus;

  // Latches `reason` (truncated to fit) without allocating.
  void set_fault_reason(std::string_view reason) noexcept;
  std::string_view fault_reason_view() const noexcept;
};

// The status object: every field above by the names of docs/protocol.md; "fault" is null or the
// reason; non-finite numbers become null (never a NaN on the wire).
nlohmann::json to_json(const StatusSnapshot& status);

}  // namespace bytewrist::ipc
