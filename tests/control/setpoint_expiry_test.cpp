// SetpointExpiry: when a setpoint's time-to-live has run out, said once, and undone by a newer one.
#include "bytewrist/control/setpoint_expiry.hpp"

#include <gtest/gtest.h>

namespace bytewrist::control {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using Verdict = SetpointExpiry::Verdict;

const MonotonicTime kSent = from_ns(1'000'000'000);

// An expiry whose first setpoint (sent at kSent with a ttl of 50 ms) has run out.
SetpointExpiry expired_first() {
  SetpointExpiry expiry;
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), kSent + milliseconds(60)),
            Verdict::expires_now);
  return expiry;
}

TEST(SetpointExpiry, KeepsASetpointWithoutTimeToLiveForever) {
  SetpointExpiry expiry;
  EXPECT_EQ(expiry.check(1, kSent, nanoseconds{0}, kSent + std::chrono::hours(24)), Verdict::live);
}

TEST(SetpointExpiry, KeepsASetpointLiveUpToAndIncludingTheEndOfItsTimeToLive) {
  SetpointExpiry expiry;
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), kSent), Verdict::live);
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), kSent + milliseconds(50)), Verdict::live);
}

TEST(SetpointExpiry, SaysOnceThatTheTimeToLiveRanOutThenThatItStaysExpired) {
  SetpointExpiry expiry;
  const MonotonicTime after = kSent + milliseconds(50) + nanoseconds(1);
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), after), Verdict::expires_now);
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), after + milliseconds(2)), Verdict::expired);
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), after + std::chrono::hours(1)),
            Verdict::expired);
}

TEST(SetpointExpiry, SaysSoAtTheFirstCheckAfterAStallLongerThanTheTimeToLive) {
  SetpointExpiry expiry;
  EXPECT_EQ(expiry.check(1, kSent, milliseconds(50), kSent + milliseconds(200)),
            Verdict::expires_now);
}

TEST(SetpointExpiry, ANewerSetpointLivesAgainForItsOwnTimeToLive) {
  SetpointExpiry expiry = expired_first();
  const MonotonicTime resent = kSent + milliseconds(100);
  EXPECT_EQ(expiry.check(2, resent, milliseconds(50), resent + milliseconds(10)), Verdict::live);
  EXPECT_EQ(expiry.check(2, resent, milliseconds(50), resent + milliseconds(51)),
            Verdict::expires_now);
}

TEST(SetpointExpiry, ANewerSetpointWithoutTimeToLiveEndsTheExpiryForGood) {
  SetpointExpiry expiry = expired_first();
  EXPECT_EQ(
      expiry.check(2, kSent + milliseconds(70), nanoseconds{0}, kSent + std::chrono::hours(1)),
      Verdict::live);
}

}  // namespace
}  // namespace bytewrist::control
