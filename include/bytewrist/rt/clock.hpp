// CLOCK_MONOTONIC in nanoseconds, and absolute-deadline sleeping on it (never wall-clock time).
#pragma once

#include <cstdint>

namespace bytewrist::rt {

std::int64_t monotonic_now_ns();

// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), resumed after signals until the deadline.
void sleep_until_ns(std::int64_t deadline_ns);

}  // namespace bytewrist::rt
