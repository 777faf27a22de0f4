// The flight recorder: the last `seconds` of the loop in a ring buffer allocated once at start,
// one StatusRecord per cycle (setpoints, commands, feedback, timing, faults). The loop records
// and, when a fault latches, only signals; a non-real-time thread freezes the ring, copies it out
// and writes it as CSV to the configured path. While a dump is being copied the loop skips
// recording (it never waits).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/loop/status_record.hpp"

namespace bytewrist::loop {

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
  void record(const StatusRecord& record) noexcept;
  void request_dump() noexcept;

  // Dump side: if a dump was requested, copies the ring (oldest first), releases it to the loop
  // and writes the CSV to `path`. Returns whether a dump was written; an error says why not.
  Expected<bool, DumpError> dump_if_requested(const std::string& path);

  // The samples in order, oldest first (for tests and dumps; call only while frozen or idle).
  std::vector<StatusRecord> copy() const;
  std::size_t size() const noexcept { return count_; }

  // One column (or one per element) for every field of visit_fields(), in its order; enums as
  // their numeric codes, times in seconds, durations in microseconds.
  static std::string csv_header();
  static std::string csv_row(const StatusRecord& record);

 private:
  std::vector<StatusRecord> ring_;
  std::size_t head_ = 0;   // next slot to write
  std::size_t count_ = 0;  // valid samples
  std::atomic<bool> frozen_{false};
  std::atomic<bool> dump_requested_{false};
};

}  // namespace bytewrist::loop
