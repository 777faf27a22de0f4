// What one cycle of the real-time loop publishes (a seqlock carries it to the socket thread, the
// systemd watchdog and the shutdown path) and records (the flight recorder's ring): one record,
// plain data only, so it copies bytewise. visit_fields() is its one field list: the status JSON
// and the flight recorder's CSV are both generated from it, so a field added there (one line)
// appears in both.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string_view>

#include "bytewrist/base/status_fields.hpp"
#include "bytewrist/base/time.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/control/fault_policy.hpp"
#include "bytewrist/robstride/messages.hpp"

namespace bytewrist::loop {

using bytewrist::FieldName;  // the status fields' names, shared with the client side

struct MotorRecord {
  int id = 0;
  bool seen = false;  // any feedback yet
  robstride::MotorMode mode = robstride::MotorMode::reset;
  std::uint8_t status_faults = 0;  // fault bits of the newest status frame
  std::uint32_t fault_word = 0;    // the newest type-21 fault word
  double position = 0, velocity = 0, torque = 0, temperature = 0;  // as the motor reports them
  double age_ms = -1.0;  // since the newest status frame; negative = never heard
  std::uint64_t reply_misses = 0;
  double cmd_position = 0, cmd_velocity = 0;  // the newest operation command (0 before any)
  // The run-time estimate of rate of position / reported velocity (control/velocity_scale.hpp).
  bool velocity_scale_known = false;
  double velocity_scale = 0;
  bool velocity_scale_off = false;  // persistently away from 1
  double kp = 0, kd = 0;            // the gains the loop commands it with (config or run time)
  // At or above limits.temperature_warning (control::TemperatureWatch, with its hysteresis).
  bool temperature_warning = false;
};

struct LoopTiming {
  double rate_hz = 0.0;
  std::uint64_t cycles = 0;  // cycles run; the watchdog checks that it moves
  std::uint64_t overruns = 0;
  std::uint64_t skipped_deadlines = 0;
  double period_mean_us = 0, period_p99_us = 0, period_max_us = 0;
  double wake_late_max_us = 0;            // worst wake-up latency after a deadline
  std::uint64_t stalls = 0;               // cycles that came a whole period or more late
  double longest_stall_ms = 0;            // the longest such gap between two cycles
  std::chrono::nanoseconds period{0};     // this cycle since the previous one
  std::chrono::nanoseconds wake_late{0};  // how late this cycle woke after its deadline
};

struct BusRecord {
  can::BusState state = can::BusState::ok;
  std::uint64_t tx = 0, rx = 0, tx_dropped = 0, error_frames = 0, unexpected_frames = 0;
  std::uint64_t foreign_frames = 0;  // command frames to the motors that this daemon did not send
  std::uint64_t reply_misses = 0;    // of all three motors
};

// The trajectory followed, or else the first one waiting for its start.
struct TrajectoryRecord {
  bool present = false;
  bool started = false;      // being followed (false: waiting for its start)
  double t0 = 0, t_end = 0;  // CLOCK_MONOTONIC seconds
  std::uint64_t points = 0;
  bool lagging = false;  // the rate or acceleration limits hold the command back from it
};

struct StatusRecord {
  MonotonicTime stamp{};  // the time of the cycle that wrote it
  control::DaemonState state = control::DaemonState::starting;
  bool fault_latched = false;
  control::FaultReason fault{};
  bool measured_valid = false;  // the measured pose passed the plausibility checks
  std::array<double, 3> rpy_meas{}, theta_meas{};
  std::array<double, 3> rpy_cmd{};       // shaped command (the measured pose while not commanding)
  std::array<double, 3> rpy_target{};    // clamped setpoint while enabled, else rpy_cmd
  std::array<double, 3> rpy_goal{};      // what the shaper heads for: hold, setpoint or stop pose
  std::array<double, 3> rpy_setpoint{};  // the newest setpoint as received
  bool setpoint_seen = false;
  bool setpoint_stale = false;
  double setpoint_age_ms = -1.0;  // negative = none yet
  TrajectoryRecord trajectory{};
  std::array<MotorRecord, 3> motors{};
  LoopTiming loop{};
  BusRecord bus{};
  std::uint64_t gains_applied = 0;  // the newest run-time gains change applied (GainsSlot)

  // The dead-man of a setpoint stream: the newest setpoint's ttl ran out with no newer one, and
  // the wrist rests where the command braked to (false while a trajectory is followed).
  bool setpoint_expired = false;

  // limits.temperature_warning and limits.temperature_fault (°C), for a client's marks.
  double temperature_limit_warning = 0, temperature_limit_fault = 0;
};

// The motors' CAN ids as the record has them, for FaultReason::describe().
inline std::array<int, 3> motor_ids(const StatusRecord& r) {
  return {r.motors[0].id, r.motors[1].id, r.motors[2].id};
}

// Values that one member alone does not say; each is one JSON key and one or more CSV columns.
struct AgeMs {
  double ms = -1.0;  // negative = none (JSON null)
};
struct ReportedMode {  // "unknown" before any feedback
  bool seen = false;
  robstride::MotorMode mode = robstride::MotorMode::reset;
};
struct MotorFaults {  // JSON: the names of both sets of bits; CSV: both numbers
  std::uint8_t status_faults = 0;
  std::uint32_t fault_word = 0;
};
struct VelocityScale {  // JSON: null until known, then the ratio; CSV: empty, then the ratio
  bool known = false;
  double ratio = 0;
};
struct VelocityScaleWarning {  // JSON: null or what to do; CSV: 1 or 0
  bool off = false;
  double ratio = 0;
};
struct LatchedFault {  // JSON: null or the reason; CSV: the kind's name, empty when none
  bool latched = false;
  control::FaultReason reason{};
  std::array<int, 3> motor_ids{};
};

// Calls visitor(FieldName, value) for every field, in CSV column order. Values are double,
// std::uint64_t, int, bool, std::array<double, 3>, MonotonicTime, std::chrono::nanoseconds,
// control::DaemonState, can::BusState, TrajectoryRecord, or one of the structs above. New fields
// go last, so that the recorder CSV's earlier columns stay where they are.
template <class Visitor>
void visit_fields(const StatusRecord& r, Visitor&& visit) {
  const auto per_motor = [&](std::string_view key, auto value_of) {
    for (int i = 0; i < 3; ++i) visit(FieldName{"motors", key, "", i}, value_of(r.motors[i]));
  };
  using M = const MotorRecord&;
  namespace field = status_field;  // the names `bytewristctl record` shares
  visit(field::t, r.stamp);
  visit(FieldName{"loop", "period_us"}, r.loop.period);
  visit(FieldName{"loop", "wake_late_us"}, r.loop.wake_late);
  visit(field::state, r.state);
  visit(FieldName{"", "rpy_setpoint", "setpoint"}, r.rpy_setpoint);
  visit(field::rpy_goal, r.rpy_goal);
  visit(field::rpy_cmd, r.rpy_cmd);
  visit(field::rpy_meas, r.rpy_meas);
  per_motor("cmd_position", [](M m) { return m.cmd_position; });
  per_motor("cmd_velocity", [](M m) { return m.cmd_velocity; });
  per_motor("position", [](M m) { return m.position; });
  per_motor("velocity", [](M m) { return m.velocity; });
  per_motor("torque", [](M m) { return m.torque; });
  per_motor("mode", [](M m) { return ReportedMode{m.seen, m.mode}; });
  per_motor("faults", [](M m) { return MotorFaults{m.status_faults, m.fault_word}; });
  visit(field::rpy_target, r.rpy_target);
  visit(field::theta_meas, r.theta_meas);
  visit(FieldName{"", "measured_valid"}, r.measured_valid);
  visit(FieldName{"", "fault"}, LatchedFault{r.fault_latched, r.fault, motor_ids(r)});
  visit(FieldName{"", "setpoint_seen"}, r.setpoint_seen);
  visit(field::setpoint_stale, r.setpoint_stale);
  visit(FieldName{"", "setpoint_age_ms"}, AgeMs{r.setpoint_age_ms});
  visit(field::trajectory, r.trajectory);
  per_motor("id", [](M m) { return m.id; });
  per_motor("seen", [](M m) { return m.seen; });
  per_motor("temperature", [](M m) { return m.temperature; });
  per_motor("age_ms", [](M m) { return AgeMs{m.age_ms}; });
  per_motor("reply_misses", [](M m) { return m.reply_misses; });
  visit(FieldName{"loop", "rate_hz"}, r.loop.rate_hz);
  visit(field::cycles, r.loop.cycles);
  visit(FieldName{"loop", "overruns"}, r.loop.overruns);
  visit(FieldName{"loop", "skipped_deadlines"}, r.loop.skipped_deadlines);
  visit(FieldName{"loop", "period_mean_us"}, r.loop.period_mean_us);
  visit(FieldName{"loop", "period_p99_us"}, r.loop.period_p99_us);
  visit(FieldName{"loop", "period_max_us"}, r.loop.period_max_us);
  visit(FieldName{"loop", "wake_latency_max_us"}, r.loop.wake_late_max_us);
  visit(FieldName{"loop", "stalls"}, r.loop.stalls);
  visit(FieldName{"loop", "longest_stall_ms"}, r.loop.longest_stall_ms);
  visit(FieldName{"bus", "state", "bus_state"}, r.bus.state);
  visit(FieldName{"bus", "tx_frames"}, r.bus.tx);
  visit(FieldName{"bus", "rx_frames"}, r.bus.rx);
  visit(FieldName{"bus", "tx_errors"}, r.bus.tx_dropped);
  visit(FieldName{"bus", "error_frames"}, r.bus.error_frames);
  visit(FieldName{"bus", "unexpected_frames"}, r.bus.unexpected_frames);
  visit(FieldName{"bus", "foreign_frames"}, r.bus.foreign_frames);
  visit(FieldName{"bus", "reply_misses", "bus_reply_misses"}, r.bus.reply_misses);
  per_motor("velocity_scale", [](M m) {
    return VelocityScale{m.velocity_scale_known, m.velocity_scale};
  });
  per_motor("velocity_scale_warning", [](M m) {
    return VelocityScaleWarning{m.velocity_scale_off, m.velocity_scale};
  });
  per_motor("kp", [](M m) { return m.kp; });
  per_motor("kd", [](M m) { return m.kd; });

  visit(FieldName{"", "setpoint_expired"}, r.setpoint_expired);

  // The temperature limits: each motor's warning flag, and the thresholds once.
  per_motor("temperature_warning", [](M m) { return m.temperature_warning; });
  visit(FieldName{"temperature_limits", "warning", "temperature_limit_warning"},
        r.temperature_limit_warning);
  visit(FieldName{"temperature_limits", "fault", "temperature_limit_fault"},
        r.temperature_limit_fault);
}

}  // namespace bytewrist::loop
