// The sleeping policy of the fixed-rate loop, free of clocks so it can be tested with injected
// time, and the loop's period statistics in a fixed-size histogram (no allocation while recording).
// Times are nanoseconds of CLOCK_MONOTONIC.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>

#include "bytewrist/base/time.hpp"

namespace bytewrist::rt {

// Absolute deadlines on a fixed grid start + k·period. When a cycle's work ends after the next
// deadline has already passed, the missed deadlines are skipped (counted as an overrun), so the
// loop never runs two steps back to back to catch up and stays on its original phase.
class DeadlineSchedule {
 public:
  DeadlineSchedule(std::chrono::nanoseconds period, MonotonicTime start);

  // Called when the loop wakes, with its wake time: the deadline to sleep until after this cycle.
  // Woken at or after that next deadline already, the loop has overrun (a whole period late).
  MonotonicTime next_deadline(MonotonicTime now);

  std::chrono::nanoseconds period() const { return period_; }
  MonotonicTime current_deadline() const { return deadline_; }
  std::uint64_t overruns() const { return overruns_; }          // wakes a period or more late
  std::uint64_t skipped_deadlines() const { return skipped_; }  // grid points never served

 private:
  std::chrono::nanoseconds period_;
  MonotonicTime deadline_;
  std::uint64_t overruns_ = 0;
  std::uint64_t skipped_ = 0;
};

struct PeriodSummary {
  std::uint64_t samples = 0;
  double mean_us = 0.0;
  double p99_us = 0.0;  // upper edge of the histogram bin holding the 99th percentile
  double max_us = 0.0;
};

// Measured periods (wake-up to wake-up) in 10 µs bins up to 100 ms, plus an overflow bin.
class PeriodStats {
 public:
  static constexpr std::int64_t kBinNs = 10'000;
  static constexpr std::size_t kBins = 10'000;

  void record(std::chrono::nanoseconds period);
  PeriodSummary summary() const;
  void reset();

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t samples_ = 0;
  double sum_ns_ = 0.0;
  std::int64_t max_ns_ = 0;
};

}  // namespace bytewrist::rt
