#include "bytewrist/loop/flight_recorder.hpp"

#include <cstdio>
#include <string_view>

namespace bytewrist::loop {

FlightRecorder::FlightRecorder(std::size_t capacity) : ring_(capacity > 0 ? capacity : 1) {}

void FlightRecorder::record(const StatusRecord& record) noexcept {
  if (frozen_.load(std::memory_order_acquire)) return;
  ring_[head_] = record;
  head_ = (head_ + 1) % ring_.size();
  if (count_ < ring_.size()) ++count_;
}

void FlightRecorder::request_dump() noexcept {
  if (frozen_.load(std::memory_order_relaxed)) return;  // a dump is already being taken
  frozen_.store(true, std::memory_order_release);
  dump_requested_.store(true, std::memory_order_release);
}

std::vector<StatusRecord> FlightRecorder::copy() const {
  std::vector<StatusRecord> out;
  out.reserve(count_);
  const std::size_t start = (head_ + ring_.size() - count_) % ring_.size();
  for (std::size_t i = 0; i < count_; ++i) out.push_back(ring_[(start + i) % ring_.size()]);
  return out;
}

namespace {

// One CSV line from visit_fields(): the header's column names or a row's cells, from the same
// calls, so the two cannot disagree.
class CsvLine {
 public:
  enum class Kind : std::uint8_t { header, row };
  explicit CsvLine(Kind kind) : kind_(kind) {}

  void operator()(const FieldName& f, double v) { cell(f, "", "%.9g", v); }
  void operator()(const FieldName& f, std::uint64_t v) {
    cell(f, "", "%llu", static_cast<unsigned long long>(v));
  }
  void operator()(const FieldName& f, int v) { cell(f, "", "%d", v); }
  void operator()(const FieldName& f, bool v) { cell(f, "", "%d", v ? 1 : 0); }
  void operator()(const FieldName& f, const std::array<double, 3>& v) {
    for (int i = 0; i < 3; ++i) cell(f, f.parts[i], "%.9g", v[i]);
  }
  void operator()(const FieldName& f, MonotonicTime t) {
    const std::int64_t ns = to_ns(t);  // seconds with every nanosecond, however long the uptime
    cell(f, "", "%lld.%09lld", static_cast<long long>(ns / 1'000'000'000),
         static_cast<long long>(ns % 1'000'000'000));
  }
  void operator()(const FieldName& f, std::chrono::nanoseconds d) {
    cell(f, "", "%.9g", static_cast<double>(d.count()) / 1e3);
  }
  void operator()(const FieldName& f, control::DaemonState v) { code(f, v); }
  void operator()(const FieldName& f, can::BusState v) { code(f, v); }
  void operator()(const FieldName& f, AgeMs v) { cell(f, "", "%.9g", v.ms); }
  void operator()(const FieldName& f, ReportedMode v) { code(f, v.mode); }
  void operator()(const FieldName& f, MotorFaults v) {
    cell(f, "", "%u", static_cast<unsigned>(v.status_faults));
    cell(FieldName{f.group, "fault_word", "", f.motor}, "", "%u",
         static_cast<unsigned>(v.fault_word));
  }
  void operator()(const FieldName& f, VelocityScale v) {
    if (v.known) {
      cell(f, "", "%.9g", v.ratio);
    } else {
      cell(f, "", "%s", "");
    }
  }
  void operator()(const FieldName& f, VelocityScaleWarning v) { cell(f, "", "%d", v.off ? 1 : 0); }
  void operator()(const FieldName& f, const LatchedFault& v) {
    // Kind names are identifiers: nothing in them can break the CSV structure.
    const std::string kind(v.latched ? control::to_string(v.reason.kind) : std::string_view());
    cell(f, "", "%s", kind.c_str());
  }

  void operator()(const FieldName& f, const TrajectoryRecord& v) {
    // Its points (0: none), then whether the command lags it.
    cell(f, "", "%llu", static_cast<unsigned long long>(v.present ? v.points : 0));
    cell(status_field::trajectory_lagging, "", "%d", v.lagging ? 1 : 0);
  }

  const std::string& text() const noexcept { return text_; }

 private:
  template <class Enum>
  void code(const FieldName& f, Enum v) {
    cell(f, "", "%d", static_cast<int>(v));
  }

  template <class... Args>
  void cell(const FieldName& f, std::string_view part, const char* format, Args... args) {
    if (cells_++ > 0) text_ += ',';
    if (kind_ == Kind::header) {
      text_ += csv_column(f, part);
      return;
    }
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, args...);
    text_ += buffer;
  }

  Kind kind_;
  std::size_t cells_ = 0;
  std::string text_;
};

}  // namespace

std::optional<std::vector<StatusRecord>> FlightRecorder::take_dump() {
  if (!dump_requested_.exchange(false, std::memory_order_acq_rel)) return std::nullopt;
  std::vector<StatusRecord> samples = copy();
  frozen_.store(false, std::memory_order_release);
  return samples;
}

std::string FlightRecorder::csv_header() {
  CsvLine line(CsvLine::Kind::header);
  visit_fields(StatusRecord{}, line);
  return line.text() + "\n";
}

std::string FlightRecorder::csv_row(const StatusRecord& record) {
  CsvLine line(CsvLine::Kind::row);
  visit_fields(record, line);
  return line.text() + "\n";
}

}  // namespace bytewrist::loop
