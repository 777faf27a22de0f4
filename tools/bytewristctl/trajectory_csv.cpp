#include "trajectory_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "bytewrist/base/status_fields.hpp"

namespace bytewrist::ctl {
namespace {

using Error = TrajectoryCsvError;

Unexpected<Error> error(Error::Kind kind, std::size_t line, std::string what) {
  return unexpected(Error{kind, line, std::move(what)});
}

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

std::vector<std::string_view> cells_of(std::string_view line) {
  std::vector<std::string_view> cells;
  for (;;) {
    const auto comma = line.find(',');
    cells.push_back(trimmed(line.substr(0, comma)));
    if (comma == std::string_view::npos) return cells;
    line.remove_prefix(comma + 1);
  }
}

constexpr std::array<std::string_view, 3> kPlainPose{"roll", "pitch", "yaw"};

std::optional<std::size_t> column(const std::vector<std::string_view>& header,
                                  std::string_view name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  return std::nullopt;
}

std::optional<double> finite_number(std::string_view cell) {
  double value = 0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (ec != std::errc() || end != cell.data() + cell.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

std::string TrajectoryCsvError::message() const {
  const std::string at = line > 0 ? "line " + std::to_string(line) + ": " : "";
  switch (kind) {
    case Kind::no_header:
      return "no header line (want t,roll,pitch,yaw or a record CSV)";
    case Kind::missing_column:
      return at + "no column " + what + " (want t,roll,pitch,yaw or a record CSV)";
    case Kind::wrong_cells:
      return at + what;
    case Kind::not_a_number:
      return at + what + " is not a finite number";
    case Kind::not_increasing:
      return at + what + ": times must increase";
    case Kind::no_rows:
      return what;
  }
  return at + what;
}

Expected<std::vector<TimedPose>, TrajectoryCsvError> read_trajectory_csv(std::istream& in) {
  std::string text;
  std::size_t line = 0;
  // The header: the first line that is not blank.
  std::vector<std::string_view> header;
  std::string header_text;
  while (std::getline(in, header_text)) {
    ++line;
    if (!trimmed(header_text).empty()) break;
  }
  if (trimmed(header_text).empty()) return error(Error::Kind::no_header, 0, "");
  header = cells_of(header_text);
  const std::size_t header_line = line;

  // A record's columns are the status fields' (t_s, rpy_target_roll, ...).
  const bool plain = column(header, "roll") || column(header, "pitch") || column(header, "yaw");
  const std::string t_name = plain ? "t" : csv_column(status_field::t);
  const auto t_column = column(header, t_name);
  if (!t_column) return error(Error::Kind::missing_column, header_line, t_name);
  std::array<std::size_t, 3> pose_columns{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const std::string name =
        plain ? std::string(kPlainPose[axis])
              : csv_column(status_field::rpy_target, status_field::rpy_target.parts[axis]);
    const auto found = column(header, name);
    if (!found) return error(Error::Kind::missing_column, header_line, name);
    pose_columns[axis] = *found;
  }
  const auto state_column = column(header, "state");

  std::vector<TimedPose> points;
  double first_t = 0;
  std::size_t previous_line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (trimmed(text).empty()) continue;
    const auto cells = cells_of(text);
    if (cells.size() != header.size()) {
      return error(
          Error::Kind::wrong_cells, line,
          std::to_string(cells.size()) + " cells, the header has " + std::to_string(header.size()));
    }
    if (state_column && cells[*state_column] != "enabled") continue;
    const auto number = [&](std::size_t index) { return finite_number(cells[index]); };
    const auto quoted = [&](std::size_t index) {
      return std::string(header[index]) + " '" + std::string(cells[index]) + "'";
    };
    const auto t = number(*t_column);
    if (!t) return error(Error::Kind::not_a_number, line, quoted(*t_column));
    TimedPose point;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto value = number(pose_columns[axis]);
      if (!value) return error(Error::Kind::not_a_number, line, quoted(pose_columns[axis]));
      point.rpy[axis] = *value;
    }
    if (points.empty()) first_t = *t;
    point.t = *t - first_t;
    // Compared after the subtraction: two times that round to one would not increase either.
    if (!points.empty() && !(point.t > points.back().t)) {
      return error(Error::Kind::not_increasing, line,
                   "t " + std::string(cells[*t_column]) + " is not after line " +
                       std::to_string(previous_line) + "'s");
    }
    previous_line = line;
    points.push_back(point);
  }
  if (points.empty()) {
    return error(Error::Kind::no_rows, 0,
                 state_column ? "no row in state enabled to play" : "no rows to play");
  }
  return points;
}

}  // namespace bytewrist::ctl
