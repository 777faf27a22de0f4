// Status objects as CSV rows (pure), for `bytewristctl record` and `circle --record`: the time, the
// state, commanded, measured and target rpy, measured linkage angles and the loop's cycle count,
// under the flight recorder's column names for the same fields (base/status_fields.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace bytewrist::ipc {

// t_s,state,rpy_cmd_roll,...,rpy_meas_roll,...,rpy_target_roll,...,theta_meas1,...,cycles,
// setpoint_stale,trajectory_lagging (no newline)
std::string status_csv_header();

// One row for a status object; `t0` (s) is subtracted from its monotonic "t". A missing or null
// value becomes an empty cell, never "nan".
std::string status_csv_row(const nlohmann::json& status, double t0);

}  // namespace bytewrist::ipc
