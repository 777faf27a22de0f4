#include <array>
#include <cmath>
#include <cstdio>

#include "bytewrist/ipc/status_csv.hpp"

#include "bytewrist/base/status_fields.hpp"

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

// The recorded fields, in column order: the flight recorder's names for the same fields.
namespace field = status_field;
constexpr std::array<FieldName, 4> kTriples{field::rpy_cmd, field::rpy_meas, field::rpy_target,
                                            field::theta_meas};
constexpr std::array<FieldName, 3> kLast{field::cycles, field::setpoint_stale,
                                         field::trajectory_lagging};

const json& value_of(const json& status, const FieldName& f) {
  return at(f.group.empty() ? status : at(status, std::string(f.group).c_str()),
            std::string(f.key).c_str());
}

}  // namespace

std::string status_csv_header() {
  std::string header = csv_column(field::t) + "," + csv_column(field::state);
  for (const FieldName& f : kTriples) {
    for (std::string_view part : f.parts) header += "," + csv_column(f, part);
  }
  for (const FieldName& f : kLast) header += "," + csv_column(f);
  return header;
}

std::string status_csv_row(const json& status, double t0) {
  std::string row = cell(value_of(status, field::t), t0);
  const json& state = value_of(status, field::state);
  row += ",";
  if (state.is_string()) {
    // State names are identifiers; anything else is kept out of the CSV structure.
    for (char c : state.get<std::string>()) {
      if (c != ',' && c != '"' && c != '\n' && c != '\r') row += c;
    }
  }
  for (const FieldName& f : kTriples) {
    for (std::size_t i = 0; i < 3; ++i) {
      // Appended piecewise: `"," + cell(...)` trips GCC 12's -Wrestrict false positive at -O3.
      row += ',';
      row += cell(element(value_of(status, f), i));
    }
  }
  row += ',';
  row += cell(value_of(status, field::cycles));
  const json& stale = value_of(status, field::setpoint_stale);
  row += stale.is_boolean() ? (stale.get<bool>() ? ",1" : ",0") : ",";
  // Empty while no trajectory is followed or waiting (a set-point stream, or nothing sent yet).
  const json& lagging = at(value_of(status, field::trajectory), "lagging");
  row += lagging.is_boolean() ? (lagging.get<bool>() ? ",1" : ",0") : ",";
  return row;
}

}  // namespace bytewrist::ipc
