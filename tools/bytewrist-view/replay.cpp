#include "replay.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include "bytewrist/base/status_fields.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/loop/status_record.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/messages.hpp"

namespace bytewrist::view {
namespace {

using json = nlohmann::json;

// The page plots this many points of a file at most (a 5 s dump at 1 kHz is 5000 rows).
constexpr std::size_t kMostPlotted = 4000;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

json& at(json& status, const FieldName& f) {
  const std::string key(f.key);
  if (f.group.empty()) return status[key];
  json& group = status[std::string(f.group)];
  return f.motor >= 0 ? group[static_cast<std::size_t>(f.motor)][key] : group[key];
}

// Fills a status object from one row, field by field in the loop's own list; a field whose
// column the file lacks is left out.
class RowObject {
 public:
  using Number = std::function<std::optional<double>(const std::string&)>;
  using Text = std::function<const std::string*(const std::string&)>;
  RowObject(Number number, Text text) : number_(std::move(number)), text_(std::move(text)) {}

  template <class Scalar>
  void operator()(const FieldName& f, const Scalar&) {
    scalar(f);
  }
  void operator()(const FieldName& f, bool) {
    if (auto v = number_(csv_column(f))) at(object_, f) = *v != 0.0;
  }
  void operator()(const FieldName& f, const std::array<double, 3>&) {
    json triple = json::array();
    for (std::string_view part : f.parts) {
      const auto v = number_(csv_column(f, part));
      triple.push_back(v ? json(*v) : json(nullptr));
    }
    if (triple != json::array({nullptr, nullptr, nullptr})) at(object_, f) = std::move(triple);
  }
  void operator()(const FieldName& f, control::DaemonState) {
    named(
        f, [](int code) { return control::to_string(static_cast<control::DaemonState>(code)); }, 6);
  }
  void operator()(const FieldName& f, can::BusState) {
    named(
        f, [](int code) { return can::to_string(static_cast<can::BusState>(code)); },
        static_cast<int>(can::BusState::restarted));
  }
  void operator()(const FieldName& f, loop::ReportedMode) {
    named(
        f, [](int code) { return robstride::mode_name(static_cast<robstride::MotorMode>(code)); },
        2);
  }
  void operator()(const FieldName& f, loop::MotorFaults) {
    const auto status_bits = number_(csv_column(f));
    const auto word = number_(csv_column(FieldName{f.group, "fault_word", "", f.motor}));
    if (!status_bits && !word) return;
    json names = json::array();
    const auto add = [&names](std::string_view name) { names.push_back(std::string(name)); };
    robstride::for_each_bit_name(robstride::status_fault_names(),
                                 static_cast<std::uint32_t>(status_bits.value_or(0)), add);
    robstride::for_each_bit_name(robstride::fault_word_names(),
                                 static_cast<std::uint32_t>(word.value_or(0)), add);
    at(object_, f) = std::move(names);
  }
  void operator()(const FieldName& f, const loop::LatchedFault&) {
    if (const std::string* kind = text_(csv_column(f))) {
      at(object_, f) = kind->empty() ? json(nullptr) : json(*kind);
    }
  }
  void operator()(const FieldName& f, const loop::TrajectoryRecord&) {
    const auto points = number_(csv_column(f));
    const auto lagging = number_(csv_column(status_field::trajectory_lagging));
    if (points && *points > 0) {
      at(object_, f) = {{"points", *points}, {"lagging", lagging.value_or(0) != 0.0}};
    } else if (points) {
      at(object_, f) = nullptr;
    }
  }

  json take() { return std::move(object_); }

 private:
  void scalar(const FieldName& f) {
    if (auto v = number_(csv_column(f))) at(object_, f) = *v;
  }
  // A code as its name (a `record` file already has the name), an unknown code as the number.
  template <class Name>
  void named(const FieldName& f, Name name, int last_code) {
    const std::string* cell = text_(csv_column(f));
    if (cell == nullptr || cell->empty()) return;
    const auto code = number_(csv_column(f));
    if (!code) {
      at(object_, f) = *cell;
    } else if (*code >= 0 && *code <= last_code) {
      at(object_, f) = std::string(name(static_cast<int>(*code)));
    } else {
      at(object_, f) = *code;
    }
  }

  Number number_;
  Text text_;
  json object_ = json::object();
};

// The plotted columns, when the file has them.
std::vector<std::string> plotted_columns() {
  std::vector<std::string> columns;
  for (const FieldName& f :
       {status_field::rpy_cmd, status_field::rpy_target, status_field::rpy_meas}) {
    for (std::string_view part : f.parts) columns.push_back(csv_column(f, part));
  }
  for (int i = 0; i < 3; ++i) {
    for (const char* key : {"cmd_position", "position", "velocity", "torque", "temperature"}) {
      columns.push_back(csv_column(FieldName{"motors", key, "", i}));
    }
  }
  return columns;
}

}  // namespace

Expected<Replay, std::string> Replay::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return unexpected(path + ": cannot open it");
  Replay replay;
  replay.path_ = path;
  std::string line;
  if (!std::getline(in, line)) return unexpected(path + ": empty, no CSV header");
  const std::vector<std::string> header = split(line);
  for (std::size_t c = 0; c < header.size(); ++c) replay.column_[header[c]] = c;
  if (!replay.column_.contains(csv_column(status_field::t))) {
    return unexpected(path + ": line 1 has no column " + csv_column(status_field::t) +
                      ": not a flight-recorder dump or a record file");
  }
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::vector<std::string> cells = split(line);
    if (cells.size() != header.size()) {
      return unexpected(path + ": line " + std::to_string(n) + " has " +
                        std::to_string(cells.size()) + " cells, the header " +
                        std::to_string(header.size()));
    }
    replay.cells_.push_back(std::move(cells));
  }
  if (replay.cells_.empty()) return unexpected(path + ": a header and no rows");
  return replay;
}

const std::string* Replay::text(std::size_t i, const std::string& column) const {
  const auto c = column_.find(column);
  return c == column_.end() || i >= cells_.size() ? nullptr : &cells_[i][c->second];
}

std::optional<double> Replay::number(std::size_t i, const std::string& column) const {
  const std::string* cell = text(i, column);
  if (cell == nullptr || cell->empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(cell->c_str(), &end);
  if (end != cell->c_str() + cell->size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

json Replay::summary() const {
  const std::string t_column = csv_column(status_field::t);
  const double t0 = number(0, t_column).value_or(0.0);
  const std::size_t step = (cells_.size() + kMostPlotted - 1) / kMostPlotted;
  json t = json::array();
  json series = json::object();
  json index = json::array();
  const std::vector<std::string> columns = plotted_columns();
  for (std::size_t i = 0; i < cells_.size(); i += step) {
    const auto ti = number(i, t_column);
    t.push_back(ti ? json(*ti - t0) : json(nullptr));
    index.push_back(i);
    for (const std::string& column : columns) {
      if (!column_.contains(column)) continue;
      const auto v = number(i, column);
      series[column].push_back(v ? json(*v) : json(nullptr));
    }
  }
  return {{"file", path_},     {"rows", cells_.size()},      {"t0", t0},
          {"t", std::move(t)}, {"row_of", std::move(index)}, {"series", std::move(series)},
          {"fault", fault()}};
}

json Replay::fault() const {
  const std::string t_column = csv_column(status_field::t);
  const double t0 = number(0, t_column).value_or(0.0);
  const auto at = [&](std::size_t i, json name, const char* kind) {
    return json{
        {"row", i}, {"t", number(i, t_column).value_or(t0) - t0}, {"name", name}, {"kind", kind}};
  };
  const std::string fault_column = csv_column(FieldName{"", "fault"});
  const std::string state_column = csv_column(status_field::state);
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const std::string* kind = text(i, fault_column);
    if (kind != nullptr && !kind->empty()) return at(i, *kind, "latched");
  }
  // A record file names the state only; the daemon's state code for fault is the recorder's.
  const auto fault_code = static_cast<double>(control::DaemonState::fault);
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const std::string* state = text(i, state_column);
    if (state != nullptr && (*state == "fault" || number(i, state_column) == fault_code)) {
      return at(i, nullptr, "state");
    }
  }
  // A dump is written when a fault latches, of the cycles before the one that latched it.
  if (column_.contains(fault_column)) return at(cells_.size() - 1, nullptr, "dump_end");
  return nullptr;
}

Expected<json, std::string> Replay::row(std::size_t i) const {
  if (i >= cells_.size()) {
    return unexpected("no row " + std::to_string(i) + ": the file has " +
                      std::to_string(cells_.size()));
  }
  RowObject object([this, i](const std::string& c) { return number(i, c); },
                   [this, i](const std::string& c) { return text(i, c); });
  loop::visit_fields(loop::StatusRecord{}, object);
  json status = object.take();
  status["row"] = i;
  return status;
}

Expected<json, std::string> Replay::pose(std::size_t i, const WristDrawing& drawing) const {
  std::array<double, 3> motor{}, theta{};
  bool have_motor = true, have_theta = true;
  for (int m = 0; m < 3; ++m) {
    const auto p = number(i, csv_column(FieldName{"motors", "position", "", m}));
    const auto t =
        number(i, csv_column(status_field::theta_meas, status_field::theta_meas.parts[m]));
    have_motor = have_motor && p.has_value();
    have_theta = have_theta && t.has_value();
    motor[m] = p.value_or(0.0);
    theta[m] = t.value_or(0.0);
  }
  if (have_motor) return drawing.from_motors(motor);
  if (have_theta) return drawing.from_theta(theta);
  return unexpected(std::string("row ") + std::to_string(i) + " has no measured position");
}

}  // namespace bytewrist::view
