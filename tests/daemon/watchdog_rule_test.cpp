// The systemd watchdog is fed only while the loop runs at least half its cycles and at most one in
// ten overruns; otherwise the decision names why not.
#include "bytewrist/daemon/watchdog_rule.hpp"

#include <gtest/gtest.h>

namespace bytewrist::daemon {
namespace {

constexpr double kRate = 500.0;
constexpr std::int64_t kSecond = 1'000'000'000;

// The last check: 10 000 cycles and 20 overruns in, at t = 100 s.
constexpr LoopSample kLast{100 * kSecond, 10'000, 20};

// One second after the last check, with these many cycles and overruns since.
LoopSample a_second_later(std::uint64_t cycles, std::uint64_t overruns) {
  return {kLast.at_ns + kSecond, kLast.cycles + cycles, kLast.overruns + overruns};
}

TEST(WatchdogRule, FeedsALoopThatKeepsItsRate) {
  const WatchdogDecision decision = decide_watchdog(kLast, a_second_later(500, 0), kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::feed);
  EXPECT_TRUE(decision.feed());
  EXPECT_EQ(decision.cycles, 500u);
  EXPECT_EQ(decision.overruns, 0u);
  EXPECT_DOUBLE_EQ(decision.expected_cycles, 500.0);
}

TEST(WatchdogRule, DoesNotFeedAtTheFirstCheckAfterStart) {
  const WatchdogDecision decision = decide_watchdog(std::nullopt, a_second_later(500, 0), kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::first_check);
  EXPECT_FALSE(decision.feed());
}

TEST(WatchdogRule, DoesNotFeedAStalledLoop) {
  const WatchdogDecision decision = decide_watchdog(kLast, a_second_later(0, 0), kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::stalled);
  EXPECT_FALSE(decision.feed());
}

TEST(WatchdogRule, FeedsWhenExactlyHalfTheCyclesRanButNotFewer) {
  EXPECT_EQ(decide_watchdog(kLast, a_second_later(250, 0), kRate).verdict, WatchdogVerdict::feed);
  const WatchdogDecision decision = decide_watchdog(kLast, a_second_later(249, 0), kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::too_few_cycles);
  EXPECT_EQ(decision.cycles, 249u);
  EXPECT_DOUBLE_EQ(decision.expected_cycles, 500.0);
}

TEST(WatchdogRule, ExpectsCyclesForTheTimeSinceTheLastCheck) {
  const LoopSample three_seconds_later{kLast.at_ns + 3 * kSecond, kLast.cycles + 700,
                                       kLast.overruns};
  const WatchdogDecision decision = decide_watchdog(kLast, three_seconds_later, kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::too_few_cycles);
  EXPECT_DOUBLE_EQ(decision.expected_cycles, 1500.0);
}

TEST(WatchdogRule, FeedsWhenOneInTenOverranButNotMore) {
  EXPECT_EQ(decide_watchdog(kLast, a_second_later(500, 50), kRate).verdict, WatchdogVerdict::feed);
  const WatchdogDecision decision = decide_watchdog(kLast, a_second_later(500, 51), kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::too_many_overruns);
  EXPECT_EQ(decision.overruns, 51u);
}

TEST(WatchdogRule, DoesNotFeedWhenTheHeartbeatWentBackwards) {
  const LoopSample restarted{kLast.at_ns + kSecond, 400, kLast.overruns};
  const WatchdogDecision decision = decide_watchdog(kLast, restarted, kRate);
  EXPECT_EQ(decision.verdict, WatchdogVerdict::counter_went_back);
  EXPECT_EQ(decision.cycles, 0u);  // not the wrapped-around difference
}

TEST(WatchdogRule, DoesNotFeedWhenTheOverrunCountWentBackwards) {
  const LoopSample torn{kLast.at_ns + kSecond, kLast.cycles + 500, kLast.overruns - 1};
  EXPECT_EQ(decide_watchdog(kLast, torn, kRate).verdict, WatchdogVerdict::counter_went_back);
}

TEST(WatchdogRule, NamesEachReasonForTheLog) {
  EXPECT_EQ(describe(WatchdogVerdict::stalled), "the loop's heartbeat did not move");
  EXPECT_EQ(describe(WatchdogVerdict::too_few_cycles), "fewer than half the expected cycles ran");
  EXPECT_EQ(describe(WatchdogVerdict::too_many_overruns), "more than one cycle in ten overran");
  EXPECT_EQ(describe(WatchdogVerdict::counter_went_back), "a loop counter went backwards");
  EXPECT_EQ(describe(WatchdogVerdict::first_check), "no earlier check to compare with");
}

}  // namespace
}  // namespace bytewrist::daemon
