#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "bytewrist/ipc/status.hpp"

namespace bytewrist::ipc {

void StatusSnapshot::set_fault_reason(std::string_view reason) noexcept {
  fault_latched = true;
  const std::size_t length = std::min(reason.size(), fault_reason.size() - 1);
  std::memcpy(fault_reason.data(), reason.data(), length);
  fault_reason[length] = '\0';
}

std::string_view StatusSnapshot::fault_reason_view() const noexcept {
  return std::string_view(fault_reason.data(), ::strnlen(fault_reason.data(), fault_reason.size()));
}

namespace {

using json = nlohmann::json;

json number(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

json triple(const std::array<double, 3>& values) {
  return json::array({number(values[0]), number(values[1]), number(values[2])});
}

json age(double ms) {
  return ms < 0.0 ? json(nullptr) : number(ms);
}

json motor_json(const MotorStatus& motor) {
  json faults = json::array();
  for (std::size_t i = 0; i < std::min(motor.fault_count, motor.faults.size()); ++i) {
    faults.push_back(std::string(motor.faults[i]));
  }
  return json{{"id", motor.id},
              {"mode", std::string(motor.mode)},
              {"position", number(motor.position)},
              {"velocity", number(motor.velocity)},
              {"torque", number(motor.torque)},
              {"temperature", number(motor.temperature)},
              {"faults", std::move(faults)},
              {"age_ms", age(motor.age_ms)}};
}

}  // namespace

json to_json(const StatusSnapshot& status) {
  json motors = json::array();
  for (const MotorStatus& motor : status.motors) motors.push_back(motor_json(motor));
  const LoopStatus& loop = status.loop;
  const BusStatus& bus = status.bus;
  return json{
      {"t", number(status.time_s)},
      {"state", std::string(status.state)},
      {"rpy_target", triple(status.rpy_target)},
      {"rpy_cmd", triple(status.rpy_cmd)},
      {"rpy_meas", triple(status.rpy_meas)},
      {"theta_meas", triple(status.theta_meas)},
      {"motors", std::move(motors)},
      {"fault",
       status.fault_latched ? json(std::string(status.fault_reason_view())) : json(nullptr)},
      {"loop",
       {{"rate_hz", number(loop.rate_hz)},
        {"cycles", loop.cycles},
        {"overruns", loop.overruns},
        {"period_mean_us", number(loop.period_mean_us)},
        {"period_p99_us", number(loop.period_p99_us)},
        {"period_max_us", number(loop.period_max_us)},
        {"wake_latency_max_us", number(loop.wake_latency_max_us)},
        {"realtime", loop.realtime}}},
      {"setpoint_stale", status.setpoint_stale},
      {"setpoint_age_ms", age(status.setpoint_age_ms)},
      {"bus",
       {{"state", std::string(bus.state)},
        {"tx_frames", bus.tx_frames},
        {"rx_frames", bus.rx_frames},
        {"tx_errors", bus.tx_errors},
        {"error_frames", bus.error_frames},
        {"reply_misses", bus.reply_misses}}},
  };
}

}  // namespace bytewrist::ipc
