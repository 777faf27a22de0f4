// The loop's account of its own timing: each cycle's time since the last, the step the shaper may
// take (never more than one period: a stall must not become a jump), the loop's own stalls (a
// cycle a whole period late or more: this process or the host did not run it), and, when run() is
// the caller, the wake-ups against their deadlines and the period statistics. No clock is read
// here: the times come in.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/loop/status_record.hpp"
#include "bytewrist/rt/schedule.hpp"

namespace bytewrist::loop {

struct CycleTime {
  std::chrono::nanoseconds since_last{0};  // since the previous cycle (one period for the first)
  double dt = 0.0;                         // the shaper's step (s): at most one period
  // The gap since the previous cycle when it was the loop's own stall (else 0), and how much of
  // it lay beyond one period: the time the motors heard nothing from the loop.
  std::chrono::nanoseconds own_stall{0};
  std::chrono::nanoseconds unheard{0};
};

class CycleTimer {
 public:
  CycleTimer(std::chrono::nanoseconds period, double rate_hz)
      : period_(period), rate_hz_(rate_hz) {}

  void begin(MonotonicTime now) noexcept { last_cycle_ = now; }
  // One cycle at `now`.
  CycleTime tick(MonotonicTime now) noexcept;
  // run()'s wake-up at `wake` for the schedule's current deadline; advances the schedule.
  void woke(MonotonicTime wake, rt::DeadlineSchedule& schedule) noexcept;

  std::uint64_t cycles() const noexcept { return cycles_; }
  // The timing part of this cycle's status record.
  LoopTiming timing(std::chrono::nanoseconds since_last) noexcept;

 private:
  std::chrono::nanoseconds period_;
  double rate_hz_;
  MonotonicTime last_cycle_{};
  std::uint64_t cycles_ = 0;
  std::uint64_t stalls_ = 0;
  std::chrono::nanoseconds longest_stall_{0};
  std::optional<MonotonicTime> previous_wake_;
  std::chrono::nanoseconds wake_late_{0};
  std::chrono::nanoseconds wake_late_max_{0};
  std::uint64_t overruns_ = 0, skipped_ = 0;
  rt::PeriodStats period_stats_;
  rt::PeriodSummary period_summary_{};
};

}  // namespace bytewrist::loop
