#include "bytewrist/daemon/interface_wait.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/stop_signals.hpp"

namespace bytewrist::daemon {
namespace {

constexpr auto kRetry = std::chrono::milliseconds(100);

std::string seconds_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", seconds);
  return text;
}

// Sleeps up to `timeout`; true when a stop signal came instead.
bool stop_signal_within(std::chrono::nanoseconds timeout) {
  const sigset_t stop = rt::stop_signals();
  timespec wait{};
  wait.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
  wait.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
  return sigtimedwait(&stop, nullptr, &wait) > 0;
}

}  // namespace

Expected<std::unique_ptr<can::CanBus>, InterfaceWaitError> open_bus_when_up(
    const std::string& interface, const std::vector<can::CanFilter>& filters, double wait_seconds,
    const WaitReporter& report) {
  using Kind = InterfaceWaitError::Kind;
  const MonotonicTime deadline = rt::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                 std::chrono::duration<double>(wait_seconds));
  const InterfaceWaitError stopped{Kind::stopped,
                                   "stopped while waiting for CAN interface '" + interface + "'"};
  std::string waiting_for;  // what the last report said; empty before the wait starts
  for (;;) {
    auto bus = can::open_bus(interface, filters);
    std::string missing;
    if (bus) {
      if (can::link_is_up(**bus)) return std::move(*bus);
      missing = "interface '" + interface + "' is down";
    } else if (bus.error().kind == can::OpenError::Kind::no_such_interface) {
      missing = bus.error().message;
    } else {
      return unexpected(InterfaceWaitError{Kind::open_failed, bus.error().message});
    }
    const MonotonicTime now = rt::now();
    if (now >= deadline) {
      // A stop that came after the last wait is still a stop, not a bus that never came.
      if (stop_signal_within(std::chrono::nanoseconds(0))) {
        return unexpected(stopped);
      }
      const std::string waited =
          wait_seconds > 0 ? " (waited " + seconds_text(wait_seconds) + ")" : "";
      return unexpected(InterfaceWaitError{Kind::timed_out, missing + waited});
    }
    if (missing != waiting_for) {
      waiting_for = missing;
      report(missing);
    }
    if (stop_signal_within(std::min<std::chrono::nanoseconds>(kRetry, deadline - now))) {
      return unexpected(stopped);
    }
  }
}

}  // namespace bytewrist::daemon
