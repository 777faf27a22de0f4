// The project's one time type: a point on CLOCK_MONOTONIC (libstdc++'s steady_clock is
// clock_gettime(CLOCK_MONOTONIC), nanosecond resolution), with std::chrono durations. Every module
// boundary that carries a time uses it; wall-clock time is never used for timing. Reading the clock
// is the rt module's job (rt/clock.hpp); the pure cores take times as arguments.
#pragma once

#include <chrono>
#include <cstdint>

namespace bytewrist {

using MonotonicClock = std::chrono::steady_clock;
using MonotonicTime = MonotonicClock::time_point;

// Nanoseconds since the clock's epoch, for plain-data records (snapshots, CSV) and back.
constexpr std::int64_t to_ns(MonotonicTime t) noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
constexpr MonotonicTime from_ns(std::int64_t ns) noexcept {
  return MonotonicTime(
      std::chrono::duration_cast<MonotonicClock::duration>(std::chrono::nanoseconds(ns)));
}

// Seconds since the clock's epoch, as the socket protocol's times ("t", a trajectory's t0) are.
constexpr double to_seconds(MonotonicTime t) noexcept {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}
constexpr MonotonicTime from_seconds(double seconds) noexcept {
  return MonotonicTime(
      std::chrono::duration_cast<MonotonicClock::duration>(std::chrono::duration<double>(seconds)));
}

}  // namespace bytewrist
