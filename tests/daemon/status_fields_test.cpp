// The one field list of the status record: every field it names is a key of the status JSON and a
// column (or columns) of the flight recorder's CSV, and a record of distinct values comes out with
// each value under its own key and in its own column, so no field can be dropped or swapped on the
// way.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bytewrist/daemon/status.hpp"
#include "bytewrist/ipc/status_csv.hpp"
#include "bytewrist/loop/flight_recorder.hpp"
#include "bytewrist/loop/status_record.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/version.hpp"

namespace bytewrist::daemon {
namespace {

using json = nlohmann::json;
using loop::FieldName;

// Every number of the record different from every other and from its default.
loop::StatusRecord distinct_record() {
  double next = 1.0;
  const auto real = [&next] { return 0.25 + next++; };
  const auto count = [&next] { return static_cast<std::uint64_t>(next++); };
  const auto triple = [&] { return std::array<double, 3>{real(), real(), real()}; };
  loop::StatusRecord r;
  r.stamp = from_ns(static_cast<std::int64_t>(count()) * 1'000'000'007);
  r.state = control::DaemonState::fault;
  r.fault_latched = true;
  r.fault = control::FaultReason{.kind = control::FaultKind::motor_silent, .motor = 2};
  r.measured_valid = true;
  r.rpy_meas = triple();
  r.theta_meas = triple();
  r.rpy_cmd = triple();
  r.rpy_target = triple();
  r.rpy_goal = triple();
  r.rpy_setpoint = triple();
  r.setpoint_seen = true;
  r.setpoint_stale = true;
  r.setpoint_age_ms = real();
  r.trajectory = {.present = true,
                  .started = true,
                  .t0 = real(),
                  .t_end = real(),
                  .points = count(),
                  .lagging = true};
  for (loop::MotorRecord& m : r.motors) {
    m.id = static_cast<int>(count());
    m.seen = true;
    m.mode = robstride::MotorMode::run;
    m.position = real();
    m.velocity = real();
    m.torque = real();
    m.temperature = real();
    m.age_ms = real();
    m.reply_misses = count();
    m.cmd_position = real();
    m.cmd_velocity = real();
    m.velocity_scale_known = true;
    m.velocity_scale = real();
    m.velocity_scale_off = true;
    m.kp = real();
    m.kd = real();
    m.temperature_warning = true;
  }
  r.temperature_limit_warning = real();
  r.temperature_limit_fault = real();
  r.motors[1].status_faults = robstride::status_fault::over_temperature;
  r.motors[2].fault_word = robstride::fault_word::stall_overload;
  r.loop.rate_hz = real();
  r.loop.cycles = count();
  r.loop.overruns = count();
  r.loop.skipped_deadlines = count();
  r.loop.stalls = count();
  r.loop.longest_stall_ms = real();
  r.loop.period_mean_us = real();
  r.loop.period_p99_us = real();
  r.loop.period_max_us = real();
  r.loop.wake_late_max_us = real();
  r.loop.period = std::chrono::nanoseconds(count() * 1000 + 250);
  r.loop.wake_late = std::chrono::nanoseconds(count() * 1000 + 250);
  r.bus.state = can::BusState::error_passive;
  r.bus.tx = count();
  r.bus.rx = count();
  r.bus.tx_dropped = count();
  r.bus.error_frames = count();
  r.bus.unexpected_frames = count();
  r.bus.foreign_frames = count();
  r.bus.reply_misses = count();
  r.setpoint_expired = true;
  return r;
}

std::vector<FieldName> field_names() {
  std::vector<FieldName> names;
  loop::visit_fields(loop::StatusRecord{},
                     [&](const FieldName& f, const auto&) { names.push_back(f); });
  return names;
}

std::string column_of(const FieldName& f, std::string_view part = "") {
  std::string column(f.column.empty() ? f.key : f.column);
  column += part;
  if (f.motor >= 0) column += std::to_string(f.motor + 1);
  return column;
}

const json* key_of(const json& status, const FieldName& f) {
  const json* object = f.group.empty() ? &status : &status.at(std::string(f.group));
  if (f.motor >= 0) object = &object->at(static_cast<std::size_t>(f.motor));
  const auto found = object->find(std::string(f.key));
  return found == object->end() ? nullptr : &*found;
}

std::vector<std::string> cells_of(std::string line) {
  if (!line.empty() && line.back() == '\n') line.pop_back();
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// The CSV as column -> cell.
std::map<std::string, std::string> csv_of(const loop::StatusRecord& record) {
  const std::vector<std::string> header = cells_of(loop::FlightRecorder::csv_header());
  const std::vector<std::string> row = cells_of(loop::FlightRecorder::csv_row(record));
  EXPECT_EQ(header.size(), row.size());
  std::map<std::string, std::string> csv;
  for (std::size_t i = 0; i < std::min(header.size(), row.size()); ++i) csv[header[i]] = row[i];
  EXPECT_EQ(csv.size(), header.size()) << "a column name repeats";
  return csv;
}

double number_in(const std::string& cell) {
  return std::stod(cell);
}

TEST(StatusFields, EveryFieldIsAKeyOfTheStatusJson) {
  const json status = to_status(loop::StatusRecord{}, false);
  for (const FieldName& f : field_names()) {
    EXPECT_NE(key_of(status, f), nullptr) << f.group << "." << f.key << " motor " << f.motor;
  }
}

TEST(StatusFields, TheStatusJsonHoldsNoKeyButTheFieldsRealtimeAndTheVersion) {
  json status = to_status(loop::StatusRecord{}, false);
  status["loop"].erase("realtime");
  EXPECT_EQ(status["version"], bytewrist::version::kVersion);
  status.erase("version");
  std::set<std::string> listed;
  for (const FieldName& f : field_names()) {
    listed.insert(std::string(f.group) + "." + std::string(f.key));
  }
  for (const auto& [key, value] : status.items()) {
    if (key == "loop" || key == "bus" || key == "temperature_limits") {
      for (const auto& [inner, ignored] : value.items()) {
        EXPECT_TRUE(listed.count(key + "." + inner)) << key << "." << inner;
      }
    } else if (key == "motors") {
      for (const json& motor : value) {
        for (const auto& [inner, ignored] : motor.items()) {
          EXPECT_TRUE(listed.count("motors." + inner)) << "motors." << inner;
        }
      }
    } else {
      EXPECT_TRUE(listed.count("." + key)) << key;
    }
  }
}

TEST(StatusFields, EveryFieldHasItsColumnInTheRecorderCsv) {
  const std::map<std::string, std::string> csv = csv_of(loop::StatusRecord{});
  for (const FieldName& f : field_names()) {
    const bool triple = csv.count(column_of(f, f.parts[0])) > 0;
    EXPECT_TRUE(csv.count(column_of(f)) || triple) << column_of(f);
  }
}

// Checks each value of the record under its key and in its column(s).
class ExpectEachValueInItsPlace {
 public:
  ExpectEachValueInItsPlace(const json& status, const std::map<std::string, std::string>& csv)
      : status_(status), csv_(csv) {}

  void operator()(const FieldName& f, double v) {
    EXPECT_EQ(json_of(f), v) << f.key;
    EXPECT_EQ(number_in(cell(f)), v) << column_of(f);
    distinct(v, f);
  }
  void operator()(const FieldName& f, std::uint64_t v) {
    EXPECT_EQ(json_of(f), v) << f.key;
    EXPECT_EQ(cell(f), std::to_string(v)) << column_of(f);
    distinct(static_cast<double>(v), f);
  }
  void operator()(const FieldName& f, int v) {
    EXPECT_EQ(json_of(f), v) << f.key;
    EXPECT_EQ(cell(f), std::to_string(v)) << column_of(f);
    distinct(v, f);
  }
  void operator()(const FieldName& f, bool v) {
    EXPECT_TRUE(v) << column_of(f) << " is left at its default";
    EXPECT_EQ(json_of(f), v) << f.key;
    EXPECT_EQ(cell(f), "1") << column_of(f);
  }
  void operator()(const FieldName& f, const std::array<double, 3>& v) {
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(json_of(f).at(i), v[i]) << f.key << "[" << i << "]";
      EXPECT_EQ(number_in(cell(f, f.parts[i])), v[i]) << column_of(f, f.parts[i]);
      distinct(v[i], f);
    }
  }
  void operator()(const FieldName& f, MonotonicTime t) {
    const std::int64_t ns = to_ns(t);
    EXPECT_DOUBLE_EQ(json_of(f).get<double>(), static_cast<double>(ns) / 1e9) << f.key;
    char text[40];
    std::snprintf(text, sizeof text, "%lld.%09lld", static_cast<long long>(ns / 1'000'000'000),
                  static_cast<long long>(ns % 1'000'000'000));
    EXPECT_EQ(cell(f), text) << column_of(f);
    distinct(static_cast<double>(ns), f);
  }
  void operator()(const FieldName& f, std::chrono::nanoseconds d) {
    const double us = static_cast<double>(d.count()) / 1e3;
    EXPECT_EQ(json_of(f), us) << f.key;
    EXPECT_EQ(number_in(cell(f)), us) << column_of(f);
    distinct(us, f);
  }
  void operator()(const FieldName& f, control::DaemonState v) {
    EXPECT_EQ(json_of(f), to_string(v));
    EXPECT_EQ(cell(f), std::to_string(static_cast<int>(v)));
  }
  void operator()(const FieldName& f, can::BusState v) {
    EXPECT_EQ(json_of(f), can::to_string(v));
    EXPECT_EQ(cell(f), std::to_string(static_cast<int>(v)));
  }
  void operator()(const FieldName& f, loop::AgeMs v) {
    EXPECT_EQ(json_of(f), v.ms) << f.key;
    EXPECT_EQ(number_in(cell(f)), v.ms) << column_of(f);
    distinct(v.ms, f);
  }
  void operator()(const FieldName& f, loop::ReportedMode v) {
    EXPECT_EQ(json_of(f), robstride::mode_name(v.mode));
    EXPECT_EQ(cell(f), std::to_string(static_cast<int>(v.mode)));
  }
  void operator()(const FieldName& f, loop::MotorFaults v) {
    json names = json::array();
    const auto add = [&names](std::string_view name) { names.push_back(std::string(name)); };
    robstride::for_each_bit_name(robstride::status_fault_names(), v.status_faults, add);
    robstride::for_each_bit_name(robstride::fault_word_names(), v.fault_word, add);
    EXPECT_EQ(json_of(f), names) << "motor " << f.motor;
    EXPECT_EQ(cell(f), std::to_string(v.status_faults));
    EXPECT_EQ(cell(FieldName{f.group, "fault_word", "", f.motor}), std::to_string(v.fault_word));
  }
  void operator()(const FieldName& f, loop::VelocityScale v) {
    EXPECT_TRUE(v.known) << column_of(f) << " is left at its default";
    EXPECT_EQ(json_of(f), v.ratio) << f.key;
    EXPECT_EQ(number_in(cell(f)), v.ratio) << column_of(f);
    distinct(v.ratio, f);
  }
  void operator()(const FieldName& f, loop::VelocityScaleWarning v) {
    EXPECT_TRUE(v.off) << column_of(f) << " is left at its default";
    char ratio[16];
    std::snprintf(ratio, sizeof ratio, "×%.2f", v.ratio);
    const std::string text = json_of(f).get<std::string>();
    EXPECT_NE(text.find(ratio), std::string::npos) << text;
    EXPECT_NE(text.find("motors[" + std::to_string(f.motor) + "].model"), std::string::npos)
        << text;
    EXPECT_EQ(cell(f), "1") << column_of(f);
  }
  void operator()(const FieldName& f, const loop::LatchedFault& v) {
    EXPECT_EQ(json_of(f), v.reason.describe(v.motor_ids));
    EXPECT_EQ(cell(f), control::to_string(v.reason.kind));
  }
  void operator()(const FieldName& f, const loop::TrajectoryRecord& v) {
    const json& object = json_of(f);
    EXPECT_EQ(object.value("t0", 0.0), v.t0);
    EXPECT_EQ(object.value("t_end", 0.0), v.t_end);
    EXPECT_EQ(object.value("points", 0u), v.points);
    EXPECT_EQ(object.value("lagging", false), v.lagging);
    EXPECT_EQ(object.value("started", false), v.started);
    EXPECT_EQ(cell(f), std::to_string(v.points)) << column_of(f);
    EXPECT_EQ(cell(FieldName{"", "trajectory_lagging"}), "1");
    distinct(v.t0, f);
    distinct(v.t_end, f);
    distinct(static_cast<double>(v.points), f);
  }

 private:
  const json& json_of(const FieldName& f) {
    const json* found = key_of(status_, f);
    static const json missing;
    EXPECT_NE(found, nullptr) << f.key;
    return found ? *found : missing;
  }
  std::string cell(const FieldName& f, std::string_view part = "") {
    const auto found = csv_.find(column_of(f, part));
    EXPECT_NE(found, csv_.end()) << column_of(f, part);
    return found == csv_.end() ? "" : found->second;
  }
  // A value met twice would let two fields be swapped unnoticed (or one left at its default).
  void distinct(double value, const FieldName& f) {
    EXPECT_NE(value, 0.0) << column_of(f) << " is left at its default";
    EXPECT_TRUE(seen_.insert(value).second) << column_of(f) << " repeats the value " << value;
  }

  const json& status_;
  const std::map<std::string, std::string>& csv_;
  std::set<double> seen_;
};

TEST(StatusFields, ARecordOfDistinctValuesShowsEachUnderItsKeyAndInItsColumn) {
  const loop::StatusRecord record = distinct_record();
  const json status = to_status(record, false);
  const std::map<std::string, std::string> csv = csv_of(record);
  loop::visit_fields(record, ExpectEachValueInItsPlace(status, csv));
}

TEST(StatusFields, TheRecordCopiesBytewiseThroughTheSeqlock) {
  EXPECT_TRUE(std::is_trivially_copyable_v<loop::StatusRecord>);
}

// `bytewristctl record` and the flight recorder speak one CSV vocabulary: each column the record
// writes is the recorder's column for the same field; "target" is rpy_target in both, and what the
// shaper heads for is the recorder's "goal".
TEST(CsvVocabulary, RecordColumnsAreFlightRecorderColumns) {
  const std::vector<std::string> recorder = cells_of(loop::FlightRecorder::csv_header());
  const std::set<std::string> known(recorder.begin(), recorder.end());
  for (const std::string& column : cells_of(ipc::status_csv_header())) {
    EXPECT_TRUE(known.contains(column)) << column;
  }
  EXPECT_TRUE(known.contains("goal_roll"));
  EXPECT_FALSE(known.contains("target_roll"));
}

}  // namespace
}  // namespace bytewrist::daemon
