// control::TrajectoryQueue: which plan is followed when, what a setpoint ends, the take-over's
// origin, and a chunk stream that runs ahead of the wrist.
#include "bytewrist/control/trajectory_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace bytewrist::control {
namespace {

MonotonicTime at(double seconds) {
  return from_seconds(seconds);
}

// Plans of a test, on the heap (each is large), built as straight moves in roll.
class Plans {
 public:
  // A plan from roll `from` at `start` to roll `to` one second later, ranked `order`.
  Trajectory* make(double start, std::uint64_t order, double from = 0.0, double to = 0.1) {
    plans_.push_back(std::make_unique<Trajectory>());
    const std::vector<TimedPose> points{{0.0, {from, 0.0, 0.0}}, {1.0, {to, 0.0, 0.0}}};
    EXPECT_TRUE(plans_.back()->build(points, start, workspace_, order));
    return plans_.back().get();
  }

 private:
  kinematics::Workspace workspace_ = *kinematics::Workspace::create(0.7, 0.02);
  std::vector<std::unique_ptr<Trajectory>> plans_;
};

bool holds(const ReleasedPlans& released, const Trajectory* plan) {
  return std::find(released.plans.begin(), released.plans.begin() + released.count, plan) !=
         released.plans.begin() + released.count;
}

const TrajectorySample kAtRest{};

TEST(TrajectoryQueue, FollowsAPlanFromItsStartOn) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  Trajectory* a = plans.make(10.0, 0);
  queue.offer(a, 0, released);
  EXPECT_FALSE(queue.advance(at(9.0), at(9.002), kAtRest, released));
  EXPECT_EQ(queue.followed(), nullptr);
  EXPECT_EQ(queue.first_waiting(), a);
  const auto reference = queue.advance(at(10.0), at(10.002), kAtRest, released);
  ASSERT_TRUE(reference);
  EXPECT_EQ(queue.followed(), a);
  EXPECT_EQ(queue.waiting(), 0u);
  EXPECT_EQ(released.count, 0u);
}

TEST(TrajectoryQueue, ANewPlanReplacesTheWaitingOnesThatStartAtOrAfterIt) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  Trajectory* later = plans.make(12.0, 0);
  Trajectory* same = plans.make(11.0, 0);
  Trajectory* earlier = plans.make(11.0, 0);
  queue.offer(later, 0, released);
  queue.offer(same, 0, released);
  EXPECT_TRUE(holds(released, later));
  queue.offer(earlier, 0, released);
  EXPECT_TRUE(holds(released, same));
  EXPECT_EQ(queue.waiting(), 1u);
  EXPECT_EQ(queue.first_waiting(), earlier);
}

TEST(TrajectoryQueue, APlanOlderThanTheNewestSetpointIsReleasedAtOnce) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  Trajectory* old = plans.make(10.0, 3);
  queue.offer(old, 4, released);
  EXPECT_EQ(released.count, 1u);
  EXPECT_TRUE(holds(released, old));
  EXPECT_EQ(queue.first_waiting(), nullptr);
}

TEST(TrajectoryQueue, ASetpointEndsEveryTrajectorySentBeforeIt) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  Trajectory* followed = plans.make(10.0, 2);
  Trajectory* before = plans.make(10.5, 2);
  Trajectory* after = plans.make(10.6, 5);
  queue.offer(followed, 0, released);
  queue.advance(at(10.0), at(10.002), kAtRest, released);
  queue.offer(before, 0, released);
  queue.offer(after, 0, released);
  queue.end_before(3, released);
  EXPECT_TRUE(holds(released, followed));
  EXPECT_TRUE(holds(released, before));
  EXPECT_FALSE(holds(released, after));
  EXPECT_EQ(queue.followed(), nullptr);
  EXPECT_EQ(queue.first_waiting(), after);
}

TEST(TrajectoryQueue, TakesOverFromTheReferenceFollowedSoFar) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  Trajectory* first = plans.make(10.0, 0, 0.0, 0.2);
  Trajectory* second = plans.make(10.5, 0, 0.3, 0.4);
  queue.offer(first, 0, released);
  queue.advance(at(10.0), at(10.002), kAtRest, released);
  queue.offer(second, 0, released);
  const MonotonicTime ahead = at(10.5);
  const auto followed_then = first->sample(ahead);
  const auto reference = queue.advance(at(10.498), ahead, kAtRest, released);
  ASSERT_TRUE(reference && reference->ahead && followed_then);
  EXPECT_EQ(queue.followed(), second);
  EXPECT_TRUE(holds(released, first));
  // The take-over starts where the first one was, at its rate: no jump.
  EXPECT_LT((reference->ahead->rpy - followed_then->rpy).norm(), 1e-12);
  EXPECT_LT((reference->ahead->rate - followed_then->rate).norm(), 1e-12);
  // This cycle's own time, before the take-over: the join continued backwards, which is where
  // the first one was then.
  ASSERT_TRUE(reference->now);
  EXPECT_LT((*reference->now - first->sample(at(10.498))->rpy).norm(), 1e-6);
}

TEST(TrajectoryQueue, TakesOverFromTheCommandWhenNoneWasFollowed) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  queue.offer(plans.make(10.0, 0, 0.3, 0.4), 0, released);
  const TrajectorySample command{{0.1, 0.05, 0.0}, {0.2, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  const auto reference = queue.advance(at(9.998), at(10.0), command, released);
  ASSERT_TRUE(reference && reference->ahead);
  EXPECT_LT((reference->ahead->rpy - command.rpy).norm(), 1e-12);
  EXPECT_LT((reference->ahead->rate - command.rate).norm(), 1e-12);
}

TEST(TrajectoryQueue, AChunkStreamThatRunsAheadIsNeverRefusedAndTheNewestAlwaysWaits) {
  // A policy's chunks at 30 Hz, each starting 0.3 s ahead: more wait at once than the queue holds.
  Plans plans;
  TrajectoryQueue queue;
  std::size_t released_total = 0;
  for (int k = 0; k < 40; ++k) {
    const double now = 10.0 + k / 30.0;
    ReleasedPlans released;
    Trajectory* chunk = plans.make(now + 0.3, 0);
    queue.offer(chunk, 0, released);
    EXPECT_FALSE(holds(released, chunk)) << "chunk " << k;
    EXPECT_LE(queue.waiting(), kMaxWaitingTrajectories);
    queue.advance(at(now), at(now + 0.002), kAtRest, released);
    released_total += released.count;
  }
  // Every chunk is followed, waiting, or was handed back: none is lost or held twice.
  EXPECT_EQ(released_total + queue.waiting() + (queue.followed() ? 1 : 0), 40u);
  EXPECT_NE(queue.followed(), nullptr);
}

TEST(TrajectoryQueue, ClearReleasesEveryPlan) {
  Plans plans;
  TrajectoryQueue queue;
  ReleasedPlans released;
  queue.offer(plans.make(10.0, 0), 0, released);
  queue.advance(at(10.0), at(10.002), kAtRest, released);
  queue.offer(plans.make(11.0, 0), 0, released);
  queue.offer(plans.make(12.0, 0), 0, released);
  queue.clear(released);
  EXPECT_EQ(released.count, 3u);
  EXPECT_EQ(queue.followed(), nullptr);
  EXPECT_EQ(queue.waiting(), 0u);
}

}  // namespace
}  // namespace bytewrist::control
