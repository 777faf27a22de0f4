#include "bytewrist/daemon/watchdog_rule.hpp"

namespace bytewrist::daemon {

WatchdogDecision decide_watchdog(const std::optional<LoopSample>& previous, const LoopSample& now,
                                 double rate_hz) {
  WatchdogDecision decision;
  if (!previous) return decision;  // first_check
  // A loop that restarted, or a torn read, must not pass for one that kept running.
  if (now.cycles < previous->cycles || now.overruns < previous->overruns) {
    decision.verdict = WatchdogVerdict::counter_went_back;
    return decision;
  }
  decision.cycles = now.cycles - previous->cycles;
  decision.overruns = now.overruns - previous->overruns;
  decision.expected_cycles = static_cast<double>(now.at_ns - previous->at_ns) / 1e9 * rate_hz;
  if (decision.cycles == 0) {
    decision.verdict = WatchdogVerdict::stalled;
  } else if (2.0 * static_cast<double>(decision.cycles) < decision.expected_cycles) {
    decision.verdict = WatchdogVerdict::too_few_cycles;
  } else if (decision.overruns * 10 > decision.cycles) {
    decision.verdict = WatchdogVerdict::too_many_overruns;
  } else {
    decision.verdict = WatchdogVerdict::feed;
  }
  return decision;
}

std::string_view describe(WatchdogVerdict verdict) {
  switch (verdict) {
    case WatchdogVerdict::feed:
      return "the loop keeps its rate and its deadlines";
    case WatchdogVerdict::first_check:
      return "no earlier check to compare with";
    case WatchdogVerdict::counter_went_back:
      return "a loop counter went backwards";
    case WatchdogVerdict::stalled:
      return "the loop's heartbeat did not move";
    case WatchdogVerdict::too_few_cycles:
      return "fewer than half the expected cycles ran";
    case WatchdogVerdict::too_many_overruns:
      return "more than one cycle in ten overran";
  }
  return "unknown";
}

}  // namespace bytewrist::daemon
