// --replay: a flight-recorder dump or a `bytewristctl record` file, read whole, served to the page
// as the live view's status objects, one per row. The columns are mapped back to status keys by
// the loop's own field list (loop::visit_fields), so the recorder's CSV and the status JSON
// cannot drift apart here either; codes (state, bus state, fault bits) come back as names.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "wrist_drawing.hpp"

namespace bytewrist::view {

class Replay {
 public:
  // A message naming the file and the line when it is not such a CSV.
  static Expected<Replay, std::string> load(const std::string& path);

  // {"file", "rows", "t": [seconds from the first row], "series": {column: [values]} of the
  //  plotted columns, "fault": fault()}
  nlohmann::json summary() const;
  // Row i as a status object (the keys its file has); a message when there is no row i.
  Expected<nlohmann::json, std::string> row(std::size_t i) const;
  // The wrist at row i: from the motor positions where the file has them, else from theta_meas.
  Expected<nlohmann::json, std::string> pose(std::size_t i, const WristDrawing& drawing) const;

  // Where the file shows a fault: {"row", "t", "name", "kind"}: "latched" (the first row whose
  // fault column names it), "state" (the first row in state fault; the file does not name it) or
  // "dump_end" (a flight-recorder dump with no fault in it: an older daemon's, which ended in the
  // cycle before the one that latched); null when the file shows none.
  nlohmann::json fault() const;

  std::size_t rows() const { return cells_.size(); }

 private:
  Replay() = default;
  // The cell of `column` in row i as a number (nullopt: no such column, empty, not a number).
  std::optional<double> number(std::size_t i, const std::string& column) const;
  const std::string* text(std::size_t i, const std::string& column) const;

  std::string path_;
  std::unordered_map<std::string, std::size_t> column_;
  std::vector<std::vector<std::string>> cells_;
};

}  // namespace bytewrist::view
