// The flight recorder: the last `seconds` of the loop (setpoints, commands, feedback, timing) in a
// ring buffer allocated once at start. The loop records one sample per cycle and, when a fault
// latches, only signals; a non-real-time thread freezes the ring, copies it out and writes it as
// CSV to the configured path. While a dump is being copied the loop skips recording (it never
// waits).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::loop {

struct RecorderSample {
  std::int64_t t_ns = 0;             // monotonic time of the cycle
  std::int64_t period_ns = 0;        // since the previous cycle
  std::int64_t wake_late_ns = 0;     // how late the loop woke after its deadline
  std::uint8_t state = 0;            // DaemonState
  std::array<double, 3> setpoint{};  // newest setpoint as received
  std::array<double, 3> target{};    // after clamping
  std::array<double, 3> rpy_cmd{};
  std::array<double, 3> rpy_meas{};
  std::array<double, 3> cmd_position{}, cmd_velocity{};
  std::array<double, 3> position{}, velocity{}, torque{};
  std::array<std::uint8_t, 3> mode{}, faults{};
};

enum class DumpErrc : std::uint8_t {
  kCannotOpen,    // the temporary file cannot be created
  kWriteFailed,   // writing it failed (disk full, I/O error)
  kCannotRename,  // it cannot replace the dump file
};

struct DumpError {
  DumpErrc code = DumpErrc::kCannotOpen;
  std::string path{};  // the dump file asked for
  int sys_errno = 0;   // kCannotOpen, kCannotRename

  // e.g. "cannot write /var/lib/bytewrist/recorder.csv.tmp: No such file or directory"
  std::string message() const;
};

class FlightRecorder {
 public:
  explicit FlightRecorder(std::size_t capacity);

  // Loop side, never blocking, never allocating.
  void record(const RecorderSample& sample) noexcept;
  void request_dump() noexcept;

  // Dump side: if a dump was requested, copies the ring (oldest first), releases it to the loop
  // and writes the CSV to `path`. Returns whether a dump was written; an error says why not.
  Expected<bool, DumpError> dump_if_requested(const std::string& path);

  // The samples in order, oldest first (for tests and dumps; call only while frozen or idle).
  std::vector<RecorderSample> copy() const;
  std::size_t size() const noexcept { return count_; }

  static std::string csv_header();
  static std::string csv_row(const RecorderSample& sample);

 private:
  std::vector<RecorderSample> ring_;
  std::size_t head_ = 0;   // next slot to write
  std::size_t count_ = 0;  // valid samples
  std::atomic<bool> frozen_{false};
  std::atomic<bool> dump_requested_{false};
};

}  // namespace bytewrist::loop
