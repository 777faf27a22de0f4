#include "bytewrist/robstride/turn_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bytewrist/robstride/position_field.hpp"

namespace bytewrist::robstride {
namespace {

using std::chrono::milliseconds;

const ModelRanges kRs05 = *find_model("RS05");  // ±50 rad/s
const ModelRanges kRs04 = *find_model("RS04");  // ±15 rad/s
constexpr milliseconds kCycle{2};
constexpr milliseconds kReportAge{20};

// Reports a shaft at `mechanical` at `at` the way a drive does (wrapped).
Expected<double, PositionDoubt> report(TurnTracker& tracker, double mechanical, MonotonicTime at,
                                       const ModelRanges& ranges = kRs05) {
  return tracker.update(wrap_to_position_field(mechanical, ranges), at);
}

TEST(TurnTracker, TakesTheFirstReportAsThePositionWithNoTurn) {
  TurnTracker tracker(kRs05, kReportAge);
  const auto position = tracker.update(-12.0, MonotonicTime{});
  ASSERT_TRUE(position);
  EXPECT_EQ(*position, -12.0);
  EXPECT_EQ(tracker.turns(), 0);
}

TEST(TurnTracker, PassesPositionsInsideTheFieldThroughUnchanged) {
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(0.0, t);
  for (double x : {0.05, 0.1, 0.0, -0.08, -0.1}) {
    t += kCycle;
    const auto position = tracker.update(x, t);
    ASSERT_TRUE(position);
    EXPECT_EQ(*position, x);
  }
}

TEST(TurnTracker, FollowsAMotorUpwardsAcrossPlusFourPi) {
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(12.5, t);
  for (double x : {12.54, 12.58, 12.62, 12.7}) {
    t += kCycle;
    const auto position = report(tracker, x, t);
    ASSERT_TRUE(position) << x;
    EXPECT_NEAR(*position, x, 1e-12);
  }
  EXPECT_EQ(tracker.turns(), 1);
}

TEST(TurnTracker, FollowsAMotorDownwardsAcrossMinusFourPi) {
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(-12.5, t);
  for (double x : {-12.55, -12.6, -12.65, -12.9}) {
    t += kCycle;
    const auto position = report(tracker, x, t);
    ASSERT_TRUE(position) << x;
    EXPECT_NEAR(*position, x, 1e-12);
  }
  EXPECT_EQ(tracker.turns(), -1);
}

TEST(TurnTracker, FollowsAMotorDitheringAcrossTheWrapAndBack) {
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(12.56, t);
  for (double x : {12.575, 12.565, 12.58, 12.56, 12.571, 12.569}) {
    t += kCycle;
    const auto position = report(tracker, x, t);
    ASSERT_TRUE(position) << x;
    EXPECT_NEAR(*position, x, 1e-12);
  }
  EXPECT_EQ(tracker.turns(), 0);
}

TEST(TurnTracker, FollowsManyTurnsBothWays) {
  // 40 rad/s for 10 s (16 wraps) and back, reported every cycle.
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(0.0, t);
  double mechanical = 0.0;
  double farthest = 0.0;
  for (int i = 1; i <= 10000; ++i) {
    mechanical += (i <= 5000 ? 40.0 : -40.0) * 0.002;
    farthest = std::max(farthest, mechanical);
    t += kCycle;
    const auto position = report(tracker, mechanical, t);
    ASSERT_TRUE(position) << "cycle " << i;
    ASSERT_NEAR(*position, mechanical, 1e-9) << "cycle " << i;
  }
  EXPECT_GT(farthest, 15 * position_field_period(kRs05));
  EXPECT_EQ(tracker.turns(), 0);
}

TEST(TurnTracker, FollowsAReportThatCameLateTogetherWithAFreshOne) {
  // Two reports read in the same cycle (a late reply and the next one): the same time, apart by
  // what the motor moved in a cycle.
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(12.5, t);
  t += kCycle;
  ASSERT_TRUE(report(tracker, 12.55, t));
  const auto position = report(tracker, 12.6, t);
  ASSERT_TRUE(position);
  EXPECT_NEAR(*position, 12.6, 1e-12);
}

TEST(TurnTracker, LosesTheTurnWhenReportsStopLongEnoughToTurnHalfAPeriod) {
  // RS05 at 50 rad/s turns half a period (12.57 rad) in 0.25 s: after 0.3 s of silence a report
  // of 12.5 could be 12.5 or a period away; nothing tells.
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(12.5, t);
  t += milliseconds(300);
  const auto position = report(tracker, 12.5, t);
  ASSERT_FALSE(position);
  EXPECT_EQ(position.error(), PositionDoubt::reports_interrupted);
  EXPECT_EQ(tracker.doubt(), PositionDoubt::reports_interrupted);
}

TEST(TurnTracker, KeepsTheTurnThroughTheSameSilenceOfASlowerModel) {
  // RS04 at 15 rad/s turns 4.7 rad in 0.3 s: less than half a period.
  TurnTracker tracker(kRs04, kReportAge);
  MonotonicTime t{};
  tracker.start(12.5, t);
  t += milliseconds(300);
  const auto position = report(tracker, 13.0, t, kRs04);
  ASSERT_TRUE(position);
  EXPECT_NEAR(*position, 13.0, 1e-12);
}

TEST(TurnTracker, LosesTheTurnOnAJumpFurtherThanTheMotorCanMove) {
  // 3 rad in one cycle: 50 rad/s reaches 1.1 rad in a cycle and the report age.
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(0.5, t);
  t += kCycle;
  const auto position = report(tracker, 3.5, t);
  ASSERT_FALSE(position);
  EXPECT_EQ(position.error(), PositionDoubt::implausible_jump);
}

TEST(TurnTracker, StaysLostForEveryLaterReportUntilStartedAgain) {
  TurnTracker tracker(kRs05, kReportAge);
  MonotonicTime t{};
  tracker.start(0.5, t);
  t += kCycle;
  ASSERT_FALSE(report(tracker, 3.5, t));
  t += kCycle;
  const auto later = report(tracker, 3.5, t);
  ASSERT_FALSE(later);
  EXPECT_EQ(later.error(), PositionDoubt::implausible_jump);
  tracker.start(3.5, t);
  t += kCycle;
  EXPECT_TRUE(report(tracker, 3.52, t));
}

TEST(TurnTracker, NamesItsDoubts) {
  EXPECT_EQ(to_string(PositionDoubt::reports_interrupted), "reports_interrupted");
  EXPECT_EQ(to_string(PositionDoubt::implausible_jump), "implausible_jump");
}

// A motor that moves within less than a period: a report names one position of its travel, so a
// silence of any length loses nothing.
TEST(TurnTracker, KnowsTheTurnAfterAnySilenceWhenTheTravelFitsOnePeriod) {
  TurnTracker tracker(kRs05, kReportAge);
  tracker.set_travel(12.45 - 8.3, 12.45 + 8.3);
  const MonotonicTime t0 = MonotonicTime{} + std::chrono::seconds(1);
  ASSERT_EQ(*report(tracker, 12.45, t0), wrap_to_position_field(12.45, kRs05));
  const auto after = report(tracker, 13.2, t0 + std::chrono::seconds(5));  // past +4pi, wrapped
  ASSERT_TRUE(after);
  EXPECT_NEAR(*after, 13.2, 1e-3);
  EXPECT_EQ(tracker.doubt(), PositionDoubt::none);
}

TEST(TurnTracker, StillLosesTheTurnAfterALongSilenceWhenTheTravelSpansMoreThanAPeriod) {
  TurnTracker tracker(kRs05, kReportAge);
  tracker.set_travel(-14.0, 14.0);
  const MonotonicTime t0 = MonotonicTime{} + std::chrono::seconds(1);
  ASSERT_TRUE(report(tracker, 12.45, t0));
  EXPECT_EQ(report(tracker, 13.2, t0 + std::chrono::seconds(5)).error(),
            PositionDoubt::reports_interrupted);
}

}  // namespace
}  // namespace bytewrist::robstride
