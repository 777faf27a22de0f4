// The project's one reading of the clock, CLOCK_MONOTONIC (never wall-clock time), and
// absolute-deadline sleeping on it. Everything that needs "now" asks here; the pure cores take the
// time as an argument instead.
#pragma once

#include "bytewrist/base/time.hpp"

namespace bytewrist::rt {

// clock_gettime(CLOCK_MONOTONIC): one system call where there is no vDSO (user-mode Linux), so the
// control loop reads it once per cycle.
MonotonicTime now() noexcept;

// CLOCK_REALTIME − CLOCK_MONOTONIC now: turns a kernel receive timestamp, which is wall-clock
// time, into monotonic time. Never used as a time. Each reading takes the realtime between two
// monotonic reads; the narrowest of `tries` readings is kept, and `uncertainty` is its width (a
// stall of the process between the reads widens one, and would skew the offset by half of it).
struct ClockOffset {
  std::chrono::nanoseconds offset{0};
  std::chrono::nanoseconds uncertainty{0};
};
ClockOffset realtime_minus_monotonic(int tries = 3) noexcept;

// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), resumed after signals until the deadline.
void sleep_until(MonotonicTime deadline) noexcept;

}  // namespace bytewrist::rt
