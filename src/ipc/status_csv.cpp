#include <cmath>
#include <cstdio>

#include "bytewrist/ipc/status_csv.hpp"

namespace bytewrist::ipc {
namespace {

using json = nlohmann::json;

std::string cell(const json& value, double offset = 0.0) {
  if (!value.is_number()) return "";
  const double number = value.get<double>() - offset;
  if (!std::isfinite(number)) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", number);
  return text;
}

const json& at(const json& object, const char* key) {
  static const json missing;
  if (!object.is_object()) return missing;
  const auto found = object.find(key);
  return found == object.end() ? missing : *found;
}

const json& element(const json& array, std::size_t i) {
  static const json missing;
  return array.is_array() && i < array.size() ? array[i] : missing;
}

}  // namespace

std::string status_csv_header() {
  return "t,state,roll_cmd,pitch_cmd,yaw_cmd,roll_meas,pitch_meas,yaw_meas,roll_target,"
         "pitch_target,yaw_target,theta1_meas,theta2_meas,theta3_meas,cycles,setpoint_stale,"
         "trajectory_lagging";
}

std::string status_csv_row(const json& status, double t0) {
  std::string row = cell(at(status, "t"), t0);
  const json& state = at(status, "state");
  row += ",";
  if (state.is_string()) {
    // State names are identifiers; anything else is kept out of the CSV structure.
    for (char c : state.get<std::string>()) {
      if (c != ',' && c != '"' && c != '\n' && c != '\r') row += c;
    }
  }
  for (const char* key : {"rpy_cmd", "rpy_meas", "rpy_target", "theta_meas"}) {
    for (std::size_t i = 0; i < 3; ++i) {
      // Appended piecewise: `"," + cell(...)` trips GCC 12's -Wrestrict false positive at -O3.
      row += ',';
      row += cell(element(at(status, key), i));
    }
  }
  row += ',';
  row += cell(at(at(status, "loop"), "cycles"));
  const json& stale = at(status, "setpoint_stale");
  row += stale.is_boolean() ? (stale.get<bool>() ? ",1" : ",0") : ",";
  // Empty while no trajectory is followed or waiting (a set-point stream, or nothing sent yet).
  const json& lagging = at(at(status, "trajectory"), "lagging");
  row += lagging.is_boolean() ? (lagging.get<bool>() ? ",1" : ",0") : ",";
  return row;
}

}  // namespace bytewrist::ipc
