// The flight recorder: the last `seconds` of the loop in a ring buffer allocated once at start,
// one StatusRecord per cycle (setpoints, commands, feedback, timing, faults). The loop records
// and, when a fault latches, records that cycle and freezes the ring; a non-real-time thread
// copies it out and releases it (docs/service.md: the dumps). While frozen the loop skips
// recording (it never waits).
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/loop/status_record.hpp"

namespace bytewrist::loop {

class FlightRecorder {
 public:
  explicit FlightRecorder(std::size_t capacity);

  // Loop side, never blocking, never allocating.
  void record(const StatusRecord& record) noexcept;
  void request_dump() noexcept;

  // Dump side: if a dump was requested, the ring's samples (oldest first, the latching cycle
  // last), and the ring released to the loop.
  std::optional<std::vector<StatusRecord>> take_dump();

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
