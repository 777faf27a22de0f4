#include "bytewrist/rt/clock.hpp"

#include <time.h>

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

std::chrono::nanoseconds realtime_minus_monotonic() noexcept {
  const std::int64_t before = read_ns(CLOCK_MONOTONIC);
  const std::int64_t real = read_ns(CLOCK_REALTIME);
  const std::int64_t after = read_ns(CLOCK_MONOTONIC);
  return std::chrono::nanoseconds(real - before - (after - before) / 2);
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
