#include "bytewrist/loop/cycle_timer.hpp"

#include <algorithm>

namespace bytewrist::loop {

using std::chrono::nanoseconds;

CycleTime CycleTimer::tick(MonotonicTime now) noexcept {
  CycleTime out;
  out.since_last = cycles_ == 0 ? period_ : now - last_cycle_;
  // A stall never turns into a jump: the shaper advances at most one period per cycle, so one
  // cycle's step (and any mix of two cycles' positions on the bus) stays what the rate allows.
  out.dt =
      std::chrono::duration<double>(std::clamp(out.since_last, nanoseconds(0), period_)).count();
  last_cycle_ = now;
  ++cycles_;
  // A cycle a whole period late or more: this process or the host did not run the loop.
  if (cycles_ > 1 && out.since_last >= 2 * period_) {
    out.own_stall = out.since_last;
    out.unheard = out.since_last - period_;
    ++stalls_;
    longest_stall_ = std::max(longest_stall_, out.since_last);
  }
  return out;
}

void CycleTimer::woke(MonotonicTime wake, rt::DeadlineSchedule& schedule) noexcept {
  // The wake-up latency, and whether the loop woke after the next deadline already (an overrun:
  // the schedule skips to the grid point ahead).
  wake_late_ = wake - schedule.current_deadline();
  wake_late_max_ = std::max(wake_late_max_, wake_late_);
  if (previous_wake_) period_stats_.record(wake - *previous_wake_);
  previous_wake_ = wake;
  schedule.next_deadline(wake);
  overruns_ = schedule.overruns();
  skipped_ = schedule.skipped_deadlines();
}

LoopTiming CycleTimer::timing(nanoseconds since_last) noexcept {
  if (cycles_ % 64 == 1) period_summary_ = period_stats_.summary();
  LoopTiming t;
  t.rate_hz = rate_hz_;
  t.cycles = cycles_;
  t.overruns = overruns_;
  t.skipped_deadlines = skipped_;
  t.stalls = stalls_;
  t.longest_stall_ms = std::chrono::duration<double, std::milli>(longest_stall_).count();
  t.period_mean_us = period_summary_.mean_us;
  t.period_p99_us = period_summary_.p99_us;
  t.period_max_us = period_summary_.max_us;
  t.wake_late_max_us = std::chrono::duration<double, std::micro>(wake_late_max_).count();
  t.period = since_last;
  t.wake_late = wake_late_;
  return t;
}

}  // namespace bytewrist::loop
