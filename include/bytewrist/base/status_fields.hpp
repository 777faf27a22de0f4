// The names of the status fields, one vocabulary for the socket's status object, the flight
// recorder's CSV and `bytewristctl record`'s CSV: each field is one JSON key and one or more CSV
// columns named from it. loop::visit_fields() names every field of the loop's record with these;
// the client side (ipc's status CSV) names the fields it records with the same constants.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace bytewrist {

// Where a field appears: in the status JSON under `key`, inside `group` ("" = the top level,
// "loop", "bus", or "motors": the object of motor `motor`, 0..2); in the CSV as `column` (the key
// when empty), with the motor's number 1..3 appended for a motor field and `parts` for each
// element of a triple.
struct FieldName {
  std::string_view group;
  std::string_view key;
  std::string_view column = {};
  int motor = -1;
  std::array<std::string_view, 3> parts = {"_roll", "_pitch", "_yaw"};
};

inline constexpr std::array<std::string_view, 3> kLinkageParts = {"1", "2", "3"};

// The CSV column of `field` (`part`: one of its parts, or "" for a single value).
inline std::string csv_column(const FieldName& field, std::string_view part = {}) {
  std::string name(field.column.empty() ? field.key : field.column);
  name += part;
  if (field.motor >= 0) name += std::to_string(field.motor + 1);
  return name;
}

// The fields both CSVs have. "target" is rpy_target: the clamped setpoint (or the trajectory's
// point) the loop follows while enabled; what the shaper heads for (hold, setpoint or stop pose) is
// the "goal".
namespace status_field {
inline constexpr FieldName t{"", "t", "t_s"};
inline constexpr FieldName state{"", "state"};
inline constexpr FieldName rpy_cmd{"", "rpy_cmd"};
inline constexpr FieldName rpy_meas{"", "rpy_meas"};
inline constexpr FieldName rpy_target{"", "rpy_target"};
inline constexpr FieldName rpy_goal{"", "rpy_goal", "goal"};
inline constexpr FieldName theta_meas{"", "theta_meas", "", -1, kLinkageParts};
inline constexpr FieldName cycles{"loop", "cycles"};
inline constexpr FieldName setpoint_stale{"", "setpoint_stale"};
inline constexpr FieldName trajectory{"", "trajectory", "trajectory_points"};
inline constexpr FieldName trajectory_lagging{"", "trajectory_lagging"};  // CSV only
}  // namespace status_field

}  // namespace bytewrist
