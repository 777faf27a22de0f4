#include "bytewrist/rt/clock.hpp"

#include <time.h>

#include <cerrno>
#include <cstdint>

namespace bytewrist::rt {

MonotonicTime now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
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
