// The CSV files `bytewristctl play` replays, read into trajectory points. A header line names the
// columns; the pose is roll,pitch,yaw with the time in t, or else rpy_target_roll,
// rpy_target_pitch,rpy_target_yaw with the time in t_s (a `record` or `circle --record` file: what
// the daemon was asked to track). With a state column only the rows in state "enabled" count.
// Times are relative to the first row that counts.
#pragma once

#include <cstddef>
#include <istream>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/timed_pose.hpp"

namespace bytewrist::ctl {

struct TrajectoryCsvError {
  enum class Kind {
    no_header,       // the file is empty
    missing_column,  // the header lacks t or a pose column
    wrong_cells,     // a row has another number of cells than the header
    not_a_number,    // a t or pose cell is not a finite number
    not_increasing,  // a row's t is not after the previous row's
    no_rows,         // no row counts (none at all, or none in state "enabled")
  };
  Kind kind;
  std::size_t line;  // 1-based; 0 for the file as a whole
  std::string what;  // the offending column, cell or values
  std::string message() const;
};

Expected<std::vector<TimedPose>, TrajectoryCsvError> read_trajectory_csv(std::istream& in);

}  // namespace bytewrist::ctl
