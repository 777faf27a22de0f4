#include "bytewrist/loop/flight_recorder.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace bytewrist::loop {

FlightRecorder::FlightRecorder(std::size_t capacity) : ring_(capacity > 0 ? capacity : 1) {}

void FlightRecorder::record(const RecorderSample& sample) noexcept {
  if (frozen_.load(std::memory_order_acquire)) return;
  ring_[head_] = sample;
  head_ = (head_ + 1) % ring_.size();
  if (count_ < ring_.size()) ++count_;
}

void FlightRecorder::request_dump() noexcept {
  if (frozen_.load(std::memory_order_relaxed)) return;  // a dump is already being taken
  frozen_.store(true, std::memory_order_release);
  dump_requested_.store(true, std::memory_order_release);
}

std::vector<RecorderSample> FlightRecorder::copy() const {
  std::vector<RecorderSample> out;
  out.reserve(count_);
  const std::size_t start = (head_ + ring_.size() - count_) % ring_.size();
  for (std::size_t i = 0; i < count_; ++i) out.push_back(ring_[(start + i) % ring_.size()]);
  return out;
}

namespace {

std::string partial_path(const std::string& path) {
  return path + ".tmp";
}

}  // namespace

std::string DumpError::message() const {
  const std::string partial = partial_path(path);
  switch (code) {
    case DumpErrc::kCannotOpen:
      return "cannot write " + partial + ": " + std::strerror(sys_errno);
    case DumpErrc::kWriteFailed:
      return "writing " + partial + " failed";
    case DumpErrc::kCannotRename:
      return "cannot rename " + partial + " to " + path + ": " + std::strerror(sys_errno);
  }
  return "cannot dump the flight recorder to " + path;
}

Expected<bool, DumpError> FlightRecorder::dump_if_requested(const std::string& path) {
  if (!dump_requested_.exchange(false, std::memory_order_acq_rel)) return false;
  const std::vector<RecorderSample> samples = copy();
  frozen_.store(false, std::memory_order_release);

  const std::string partial = partial_path(path);
  {
    std::ofstream out(partial, std::ios::trunc);
    if (!out)
      return unexpected(DumpError{.code = DumpErrc::kCannotOpen, .path = path, .sys_errno = errno});
    out << csv_header();
    for (const RecorderSample& s : samples) out << csv_row(s);
    if (!out.flush()) return unexpected(DumpError{.code = DumpErrc::kWriteFailed, .path = path});
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    return unexpected(DumpError{.code = DumpErrc::kCannotRename, .path = path, .sys_errno = errno});
  }
  return true;
}

std::string FlightRecorder::csv_header() {
  std::string h = "t_s,period_us,wake_late_us,state";
  for (const char* group : {"setpoint", "target", "rpy_cmd", "rpy_meas"}) {
    for (const char* axis : {"roll", "pitch", "yaw"}) h += std::string(",") + group + "_" + axis;
  }
  for (const char* field :
       {"cmd_position", "cmd_velocity", "position", "velocity", "torque", "mode", "faults"}) {
    for (int m = 1; m <= 3; ++m) h += "," + std::string(field) + std::to_string(m);
  }
  return h + "\n";
}

std::string FlightRecorder::csv_row(const RecorderSample& s) {
  char buffer[64];
  std::string row;
  auto add = [&](double v) {
    std::snprintf(buffer, sizeof buffer, row.empty() ? "%.9g" : ",%.9g", v);
    row += buffer;
  };
  add(static_cast<double>(s.t_ns) / 1e9);
  add(static_cast<double>(s.period_ns) / 1e3);
  add(static_cast<double>(s.wake_late_ns) / 1e3);
  add(s.state);
  for (const auto* group : {&s.setpoint, &s.target, &s.rpy_cmd, &s.rpy_meas, &s.cmd_position,
                            &s.cmd_velocity, &s.position, &s.velocity, &s.torque}) {
    for (double v : *group) add(v);
  }
  for (std::uint8_t v : s.mode) add(v);
  for (std::uint8_t v : s.faults) add(v);
  return row + "\n";
}

}  // namespace bytewrist::loop
