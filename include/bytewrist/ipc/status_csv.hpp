// Status objects as CSV rows (pure), for `bytewristctl record` and `circle --record`: the time, the
// state, commanded, measured and target rpy, measured linkage angles and the loop's cycle count.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace bytewrist::ipc {

// t,state,roll_cmd,pitch_cmd,yaw_cmd,roll_meas,...,theta3_meas,cycles,setpoint_stale,trajectory_lagging
// (no newline)
std::string status_csv_header();

// One row for a status object; `t0` (s) is subtracted from its monotonic "t". A missing or null
// value becomes an empty cell, never "nan".
std::string status_csv_row(const nlohmann::json& status, double t0);

}  // namespace bytewrist::ipc
