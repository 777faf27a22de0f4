#include "bytewrist/rt/clock.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>

namespace bytewrist::rt {

namespace {

std::int64_t read_ns(clockid_t clock) noexcept {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

ClockOffset realtime_minus_monotonic(int tries) noexcept {
  ClockOffset best{std::chrono::nanoseconds(0), std::chrono::nanoseconds::max()};
  for (int i = 0; i < std::max(tries, 1); ++i) {
    const std::int64_t before = read_ns(CLOCK_MONOTONIC);
    const std::int64_t real = read_ns(CLOCK_REALTIME);
    const std::int64_t after = read_ns(CLOCK_MONOTONIC);
    const std::chrono::nanoseconds width(after - before);
    if (width < best.uncertainty) {
      best = ClockOffset{std::chrono::nanoseconds(real - before - (after - before) / 2), width};
    }
  }
  return best;
}

MonotonicTime now() noexcept {
  return from_ns(read_ns(CLOCK_MONOTONIC));
}

void sleep_until(MonotonicTime deadline) noexcept {
  const std::int64_t ns = to_ns(deadline);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace bytewrist::rt
