#include "bytewrist/control/following_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bytewrist::control {
namespace {

using std::chrono::milliseconds;

class FollowingWatchTest : public ::testing::Test {
 protected:
  FollowingWatchTest() {
    for (auto& m : motors) m.commanded = true;
    limits.window = 0.3;
    limits.time = milliseconds(200);
  }
  std::optional<FaultReason> at(int ms) {
    return watch.check(motors, limits, MonotonicTime{} + milliseconds(ms));
  }
  MotorObservations motors{};
  FollowingLimits limits;
  FollowingWatch watch;
};

TEST_F(FollowingWatchTest, AMotorWithinItsWindowIsFollowing) {
  motors[0].command = 0.3;  // on the window's edge
  motors[2].command = -0.29;
  for (int ms = 0; ms <= 1000; ms += 2) EXPECT_FALSE(at(ms)) << ms;
}

TEST_F(FollowingWatchTest, LatchesOnceAMotorHasBeenOutOfItsWindowForLongerThanTheTime) {
  motors[2].position = 5.0;
  motors[2].command = 5.31;
  EXPECT_FALSE(at(0));
  EXPECT_FALSE(at(200));  // exactly the time: not longer
  const auto fault = at(202);
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::following_error);
  EXPECT_EQ(fault->motor, 2);
  EXPECT_EQ(fault->bits, 310u);  // mrad
  EXPECT_EQ(fault->describe({1, 2, 3}),
            "following_error: motor 3 (id 3): 0.310 rad from its command for longer than "
            "limits.following_time (a jammed linkage, a drive in another mode or protocol, or "
            "another program commanding it)");
}

TEST_F(FollowingWatchTest, ABriefExcursionRestartsTheClock) {
  motors[1].command = 0.5;
  EXPECT_FALSE(at(0));
  EXPECT_FALSE(at(150));
  motors[1].position = 0.4;  // back inside
  EXPECT_FALSE(at(152));
  motors[1].position = 0.0;
  EXPECT_FALSE(at(154));
  EXPECT_FALSE(at(350));
  EXPECT_TRUE(at(356));
}

TEST_F(FollowingWatchTest, AMotorUnderNoPositionCommandIsNotJudged) {
  motors[0].command = 2.0;
  motors[0].commanded = false;  // damping or stop frames
  for (int ms = 0; ms <= 1000; ms += 2) EXPECT_FALSE(at(ms)) << ms;
}

TEST_F(FollowingWatchTest, ANonFiniteErrorIsOutOfTheWindow) {
  motors[0].position = std::nan("");
  EXPECT_FALSE(at(0));
  const auto fault = at(202);
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->motor, 0);
}

TEST_F(FollowingWatchTest, ResetForgetsHowLongAMotorHasBeenOut) {
  motors[0].command = 1.0;
  EXPECT_FALSE(at(0));
  watch.reset();
  EXPECT_FALSE(at(150));
  EXPECT_FALSE(at(350));
  EXPECT_TRUE(at(352));
}

}  // namespace
}  // namespace bytewrist::control
