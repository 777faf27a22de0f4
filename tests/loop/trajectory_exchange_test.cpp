// TrajectoryExchange: plans change hands whole, none is lost, none is handed out twice.
#include "bytewrist/loop/trajectory_exchange.hpp"

#include <gtest/gtest.h>

#include <set>

namespace bytewrist::loop {
namespace {

TEST(TrajectoryExchange, HandsTheSubmittedPlansToTheLoopInOrder) {
  TrajectoryExchange exchange;
  control::Trajectory* first = exchange.acquire();
  exchange.submit(first);
  control::Trajectory* second = exchange.acquire();
  exchange.submit(second);
  EXPECT_NE(first, second);
  EXPECT_EQ(exchange.take(), first);
  EXPECT_EQ(exchange.take(), second);
  EXPECT_EQ(exchange.take(), nullptr);
}

TEST(TrajectoryExchange, HandsOutEveryPlanOnceAndNoMoreUntilOneIsReleased) {
  TrajectoryExchange exchange;
  std::set<control::Trajectory*> out;
  for (std::size_t i = 0; i < TrajectoryExchange::kPlans; ++i) {
    control::Trajectory* plan = exchange.acquire();
    ASSERT_NE(plan, nullptr);
    out.insert(plan);
    exchange.submit(plan);
  }
  EXPECT_EQ(out.size(), TrajectoryExchange::kPlans);
  EXPECT_EQ(exchange.acquire(), nullptr);
  control::Trajectory* taken = exchange.take();
  exchange.release(taken);
  EXPECT_EQ(exchange.acquire(), taken);
}

TEST(TrajectoryExchange, GivesAnAcquiredPlanThatWasNotSubmittedAgain) {
  TrajectoryExchange exchange;
  control::Trajectory* plan = exchange.acquire();
  EXPECT_EQ(exchange.acquire(), plan);
  EXPECT_EQ(exchange.take(), nullptr);
}

}  // namespace
}  // namespace bytewrist::loop
