#include "bytewrist/daemon/status.hpp"

#include "bytewrist/can/bus.hpp"
#include "bytewrist/robstride/faults.hpp"

namespace bytewrist::daemon {

namespace {

// A controller restarted after bus-off is error-active again; clients see it as such (the bus-off
// itself has latched a fault already).
std::string_view bus_state_name(std::uint8_t state) {
  const auto bus = static_cast<can::BusState>(state);
  return can::to_string(bus == can::BusState::restarted ? can::BusState::ok : bus);
}

void add_fault_names(ipc::MotorStatus& out, std::span<const robstride::NamedBit> table,
                     std::uint32_t bits) {
  robstride::for_each_bit_name(table, bits, [&out](std::string_view name) {
    if (out.fault_count < out.faults.size()) out.faults[out.fault_count++] = name;
  });
}

}  // namespace

ipc::StatusSnapshot to_status(const loop::LoopSnapshot& s, bool realtime) {
  ipc::StatusSnapshot out;
  out.time_s = std::chrono::duration<double>(s.stamp.time_since_epoch()).count();
  out.state = to_string(s.state);
  out.rpy_target = s.rpy_target;
  out.rpy_cmd = s.rpy_cmd;
  out.rpy_meas = s.rpy_meas;
  out.theta_meas = s.theta_meas;
  std::uint64_t misses = 0;
  for (int i = 0; i < 3; ++i) {
    const loop::MotorSnapshot& m = s.motors[i];
    ipc::MotorStatus& o = out.motors[i];
    o.id = m.id;
    o.mode = m.seen ? robstride::mode_name(m.mode) : std::string_view("unknown");
    o.position = m.position;
    o.velocity = m.velocity;
    o.torque = m.torque;
    o.temperature = m.temperature;
    add_fault_names(o, robstride::status_fault_names(), m.status_faults);
    add_fault_names(o, robstride::fault_word_names(), m.fault_word);
    o.age_ms = m.age_ms;
    misses += m.reply_misses;
  }
  if (s.fault_latched) {
    std::array<int, 3> ids{s.motors[0].id, s.motors[1].id, s.motors[2].id};
    out.set_fault_reason(s.fault.describe(ids));
  }
  out.loop.rate_hz = s.loop.rate_hz;
  out.loop.cycles = s.loop.cycles;
  out.loop.overruns = s.loop.overruns;
  out.loop.period_mean_us = s.loop.period_mean_us;
  out.loop.period_p99_us = s.loop.period_p99_us;
  out.loop.period_max_us = s.loop.period_max_us;
  out.loop.wake_latency_max_us = s.loop.wake_late_max_us;
  out.loop.realtime = realtime;
  out.setpoint_stale = s.setpoint_stale;
  out.setpoint_age_ms = s.setpoint_age_ms;
  out.bus.state = bus_state_name(s.bus_state);
  out.bus.tx_frames = s.tx;
  out.bus.rx_frames = s.rx;
  out.bus.tx_errors = s.tx_dropped;
  out.bus.error_frames = s.error_frames;
  out.bus.reply_misses = misses;
  return out;
}

}  // namespace bytewrist::daemon
