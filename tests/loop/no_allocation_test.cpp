// The loop body allocates nothing after start: every operator new (and malloc through it) in this
// binary is counted while `counting` is set, around ControlLoop::cycle() only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "loop/loop_rig.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// AddressSanitizer replaces operator new and delete itself and pairs what libstdc++ allocates
// inside its shared library with its own delete: replacements here would mismatch those pairs (and
// abort every test of this binary). The allocation count runs in the normal build.
constexpr bool kCountingBuild = false;
#else
constexpr bool kCountingBuild = true;

// These replacements pair malloc with free by design; gcc, seeing them inlined into gtest's own
// new/delete pairs, would flag them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#endif

namespace bytewrist::loop {
namespace {

using testing::LoopRig;

// Runs `cycles` loop cycles with allocation counting on around each cycle() (not around the
// emulated motors, which are the test's side of the wire).
long allocations_over(LoopRig& rig, int cycles) {
  allocations = 0;
  for (int i = 0; i < cycles; ++i) {
    rig.now += LoopRig::kPeriod;
    rig.deliver_replies();
    counting = true;
    rig.loop->cycle(rig.now);
    counting = false;
    rig.take_sent();
  }
  return allocations.load();
}

// Enabled, and a setpoint to track.
void enable_and_track(LoopRig& rig) {
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  rig.channels.setpoints.write({0.4, 0.3, -1.0}, rig.now);
}

TEST(NoAllocation, CountsAnAllocationWhenThereIsOne) {
  if (!kCountingBuild) GTEST_SKIP() << "operator new is AddressSanitizer\'s in this build";
  // The counter itself works: a deliberate allocation inside the window is seen.
  allocations = 0;
  counting = true;
  auto* p = new int(7);
  counting = false;
  delete p;
  EXPECT_EQ(allocations.load(), 1);
}

TEST(NoAllocation, LoopCyclesAllocateNothingWhileReady) {
  if (!kCountingBuild) GTEST_SKIP() << "operator new is AddressSanitizer\'s in this build";
  LoopRig rig({0.2, -0.1, 0.1});
  rig.run(10);
  EXPECT_EQ(allocations_over(rig, 500), 0);
}

TEST(NoAllocation, LoopCyclesAllocateNothingWhileEnabledAndTracking) {
  if (!kCountingBuild) GTEST_SKIP() << "operator new is AddressSanitizer\'s in this build";
  LoopRig rig({0.2, -0.1, 0.1});
  enable_and_track(rig);
  EXPECT_EQ(allocations_over(rig, 500), 0);
  rig.channels.setpoints.write({-5.0, 5.0, 2.0}, rig.now);  // clamped
  EXPECT_EQ(allocations_over(rig, 500), 0);
}

TEST(NoAllocation, LoopCyclesAllocateNothingWhileTakingRunTimeGains) {
  if (!kCountingBuild) GTEST_SKIP() << "operator new is AddressSanitizer\'s in this build";
  LoopRig rig({0.2, -0.1, 0.1});
  enable_and_track(rig);
  rig.channels.gains.write(0, 30.0, 0.6);
  rig.channels.gains.write(2, 12.0, 0.3);
  EXPECT_EQ(allocations_over(rig, 500), 0);
  EXPECT_EQ(rig.snapshot().motors[2].kp, 12.0);
}

TEST(NoAllocation, LoopCyclesAllocateNothingWhileTakingOverAndFollowingTrajectories) {
  if (!kCountingBuild) GTEST_SKIP() << "operator new is AddressSanitizer\'s in this build";
  LoopRig rig({0.2, -0.1, 0.1});
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  const double now = to_seconds(rig.now);
  // Built and submitted on the test's side, as the socket thread does; taken, joined, sampled and
  // given back inside the counted cycles.
  for (int chunk = 0; chunk < 3; ++chunk) {
    std::vector<TimedPose> points;
    for (int k = 0; k <= 100; ++k) points.push_back({0.01 * k, {0.1 + 0.001 * k, -0.1, 0.1}});
    control::Trajectory* plan = rig.channels.trajectories.acquire();
    ASSERT_NE(plan, nullptr);
    ASSERT_TRUE(plan->build(points, now + 0.3 * chunk, rig.controller.workspace(),
                            rig.channels.setpoints.written()));
    rig.channels.trajectories.submit(plan);
    EXPECT_EQ(allocations_over(rig, 150), 0);
  }
  EXPECT_TRUE(rig.snapshot().trajectory.started);
}

TEST(NoAllocation, LoopCyclesAllocateNothingThroughAFaultAndItsSafeState) {
  if (!kCountingBuild) GTEST_SKIP() << "operator new is AddressSanitizer\'s in this build";
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.inject("silent 3");
  EXPECT_EQ(allocations_over(rig, 200), 0);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::fault);
}

}  // namespace
}  // namespace bytewrist::loop
