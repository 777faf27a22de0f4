// When bytewristd feeds the systemd watchdog (WATCHDOG=1): only while the control loop is alive and
// keeps its deadlines, judged from its counters at two checks. Pure: the caller samples the loop
// and the clock, asks, and sends or logs.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace bytewrist::daemon {

// The loop's counters at one check.
struct LoopSample {
  std::int64_t at_ns = 0;      // monotonic clock
  std::uint64_t cycles = 0;    // the heartbeat: cycles run since the loop started
  std::uint64_t overruns = 0;  // of those, the cycles that ended after their deadline
};

enum class WatchdogVerdict : std::uint8_t {
  feed,
  first_check,        // nothing to compare with yet
  counter_went_back,  // a counter is below its value at the last check
  stalled,            // the heartbeat did not move
  too_few_cycles,     // fewer than half the cycles the loop's rate expects ran
  too_many_overruns,  // more than one cycle in ten ended late
};

struct WatchdogDecision {
  WatchdogVerdict verdict = WatchdogVerdict::first_check;
  std::uint64_t cycles = 0;    // since the last check (0 unless both counters moved forward)
  std::uint64_t overruns = 0;  // since the last check (0 unless both counters moved forward)
  double expected_cycles = 0;  // at the loop's rate over the time since the last check

  bool feed() const { return verdict == WatchdogVerdict::feed; }
};

// previous: the sample of the last check, none at the first check after start.
WatchdogDecision decide_watchdog(const std::optional<LoopSample>& previous, const LoopSample& now,
                                 double rate_hz);

// Why the watchdog was not fed, as a phrase for the log ("the heartbeat did not move").
std::string_view describe(WatchdogVerdict verdict);

}  // namespace bytewrist::daemon
