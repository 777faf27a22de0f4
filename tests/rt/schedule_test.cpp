#include "bytewrist/rt/schedule.hpp"

#include <gtest/gtest.h>

namespace bytewrist::rt {
namespace {

using std::chrono::nanoseconds;

constexpr nanoseconds kPeriod{2'000'000};  // 2 ms
// A point of the injected clock, in nanoseconds from its origin.
constexpr MonotonicTime t(std::int64_t ns) {
  return from_ns(ns);
}

TEST(DeadlineSchedule, SleepsUntilTheNextGridPointWhenOnTime) {
  DeadlineSchedule schedule(kPeriod, t(1'000'000'000));
  EXPECT_EQ(schedule.next_deadline(t(1'000'300'000)), t(1'002'000'000));
  EXPECT_EQ(schedule.next_deadline(t(1'002'500'000)), t(1'004'000'000));
  EXPECT_EQ(schedule.overruns(), 0u);
}

TEST(DeadlineSchedule, KeepsTheGridWhenAWakeUpIsLate) {
  DeadlineSchedule schedule(kPeriod, t(0));
  // Work ended late within the period: the next deadline stays on the grid (no drift).
  EXPECT_EQ(schedule.next_deadline(t(1'900'000)), t(2'000'000));
  EXPECT_EQ(schedule.next_deadline(t(3'999'000)), t(4'000'000));
}

TEST(DeadlineSchedule, CountsAnOverrunAndSkipsTheMissedDeadlineInsteadOfADoubleStep) {
  DeadlineSchedule schedule(kPeriod, t(0));
  // The cycle started at 0 ends at 2.5 ms: deadline 2 ms is gone. Running at once would be a
  // double step; the next deadline is 4 ms.
  EXPECT_EQ(schedule.next_deadline(t(2'500'000)), t(4'000'000));
  EXPECT_EQ(schedule.overruns(), 1u);
  EXPECT_EQ(schedule.skipped_deadlines(), 1u);
}

TEST(DeadlineSchedule, SkipsSeveralMissedDeadlinesAfterALongStall) {
  DeadlineSchedule schedule(kPeriod, t(0));
  EXPECT_EQ(schedule.next_deadline(t(9'100'000)), t(10'000'000));
  EXPECT_EQ(schedule.overruns(), 1u);
  EXPECT_EQ(schedule.skipped_deadlines(), 4u);
}

TEST(DeadlineSchedule, TreatsEndingExactlyOnTheDeadlineAsAnOverrun) {
  DeadlineSchedule schedule(kPeriod, t(0));
  EXPECT_EQ(schedule.next_deadline(t(2'000'000)), t(4'000'000));
  EXPECT_EQ(schedule.overruns(), 1u);
}

TEST(DeadlineSchedule, RunsAnInjectedClockWithJitterWithoutEverSteppingTwiceInOnePeriod) {
  DeadlineSchedule schedule(kPeriod, t(0));
  MonotonicTime now = t(0);
  MonotonicTime previous_deadline = t(0);
  // Injected clock: the work takes 0.5 ms, every 7th cycle a 3 ms stall.
  for (int i = 1; i <= 100; ++i) {
    now += nanoseconds(i % 7 == 0 ? 3'000'000 : 500'000);
    const MonotonicTime deadline = schedule.next_deadline(now);
    ASSERT_GT(deadline, now);
    ASSERT_EQ(to_ns(deadline) % kPeriod.count(), 0);
    ASSERT_GE(deadline - previous_deadline, kPeriod);
    previous_deadline = deadline;
    now = deadline;  // the sleep lands exactly on the deadline
  }
  EXPECT_EQ(schedule.overruns(), 14u);
}

TEST(PeriodStats, SummarisesMeanMaxAndP99) {
  PeriodStats stats;
  for (int i = 0; i < 99; ++i) stats.record(nanoseconds(2'000'000));
  stats.record(nanoseconds(5'000'000));
  const PeriodSummary s = stats.summary();
  EXPECT_EQ(s.samples, 100u);
  EXPECT_NEAR(s.mean_us, 2030.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.max_us, 5000.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 2010.0);  // upper edge of the 2.00-2.01 ms bin
}

TEST(PeriodStats, ReportsPeriodsBeyondTheHistogramThroughTheMaximum) {
  PeriodStats stats;
  stats.record(nanoseconds(500'000'000));
  const PeriodSummary s = stats.summary();
  EXPECT_DOUBLE_EQ(s.max_us, 500'000.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 500'000.0);
}

TEST(PeriodStats, IsEmptyAfterReset) {
  PeriodStats stats;
  stats.record(nanoseconds(1'000'000));
  stats.reset();
  EXPECT_EQ(stats.summary().samples, 0u);
}

}  // namespace
}  // namespace bytewrist::rt
