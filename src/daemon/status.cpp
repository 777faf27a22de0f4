#include "bytewrist/daemon/status.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "bytewrist/can/bus.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/version.hpp"

namespace bytewrist::daemon {

namespace {

using json = nlohmann::json;

json number(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

// A controller restarted after bus-off is error-active again; clients see it as such (the bus-off
// itself has latched a fault already).
std::string_view bus_state_name(can::BusState state) {
  return can::to_string(state == can::BusState::restarted ? can::BusState::ok : state);
}

std::string velocity_scale_warning(double ratio, int motor) {
  char text[256];
  std::snprintf(text, sizeof text,
                "velocity scale off by ×%.2f while moving: the drive may use other ranges (e.g. "
                "the SDK's) or motors[%d].model is wrong; see bytewristctl commission "
                "(docs/commissioning.md)",
                ratio, motor);
  return text;
}

// The status object, one key per field of loop::visit_fields().
class StatusObject {
 public:
  void operator()(const loop::FieldName& f, double v) { at(f) = number(v); }
  void operator()(const loop::FieldName& f, std::uint64_t v) { at(f) = v; }
  void operator()(const loop::FieldName& f, int v) { at(f) = v; }
  void operator()(const loop::FieldName& f, bool v) { at(f) = v; }
  void operator()(const loop::FieldName& f, const std::array<double, 3>& v) {
    at(f) = json::array({number(v[0]), number(v[1]), number(v[2])});
  }
  void operator()(const loop::FieldName& f, MonotonicTime t) { at(f) = number(to_seconds(t)); }
  void operator()(const loop::FieldName& f, std::chrono::nanoseconds d) {
    at(f) = number(std::chrono::duration<double, std::micro>(d).count());
  }
  void operator()(const loop::FieldName& f, control::DaemonState v) {
    at(f) = std::string(to_string(v));
  }
  void operator()(const loop::FieldName& f, can::BusState v) {
    at(f) = std::string(bus_state_name(v));
  }
  void operator()(const loop::FieldName& f, loop::AgeMs v) {
    at(f) = v.ms < 0.0 ? json(nullptr) : number(v.ms);
  }
  void operator()(const loop::FieldName& f, loop::ReportedMode v) {
    at(f) = std::string(v.seen ? robstride::mode_name(v.mode) : std::string_view("unknown"));
  }
  void operator()(const loop::FieldName& f, loop::MotorFaults v) {
    // The status bits first, then the fault word's.
    json names = json::array();
    const auto add = [&names](std::string_view name) { names.push_back(std::string(name)); };
    robstride::for_each_bit_name(robstride::status_fault_names(), v.status_faults, add);
    robstride::for_each_bit_name(robstride::fault_word_names(), v.fault_word, add);
    at(f) = std::move(names);
  }
  void operator()(const loop::FieldName& f, loop::VelocityScale v) {
    at(f) = v.known ? number(v.ratio) : json(nullptr);
  }
  void operator()(const loop::FieldName& f, loop::VelocityScaleWarning v) {
    at(f) = v.off ? json(velocity_scale_warning(v.ratio, f.motor)) : json(nullptr);
  }
  void operator()(const loop::FieldName& f, const loop::LatchedFault& v) {
    at(f) = v.latched ? json(v.reason.describe(v.motor_ids)) : json(nullptr);
  }

  void operator()(const loop::FieldName& f, const loop::TrajectoryRecord& v) {
    at(f) = v.present ? json{{"t0", v.t0},
                             {"t_end", v.t_end},
                             {"points", v.points},
                             {"lagging", v.lagging},
                             {"started", v.started}}
                      : json(nullptr);
  }

  json take() { return std::move(object_); }

 private:
  json& at(const loop::FieldName& f) {
    const std::string key(f.key);
    if (f.group.empty()) return object_[key];
    json& group = object_[std::string(f.group)];
    return f.motor >= 0 ? group[static_cast<std::size_t>(f.motor)][key] : group[key];
  }

  json object_ = json::object();
};

}  // namespace

json to_status(const loop::StatusRecord& record, bool realtime) {
  StatusObject status;
  loop::visit_fields(record, status);
  json object = status.take();
  object["loop"]["realtime"] = realtime;
  object["version"] = version::kVersion;
  return object;
}

}  // namespace bytewrist::daemon
