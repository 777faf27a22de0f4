// The set of motors on one bus and its queue of frames to send.
#include "bytewrist/emu/emulator.hpp"

#include <gtest/gtest.h>

#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::emu {
namespace {

namespace rs = robstride;
using std::chrono::microseconds;
using std::chrono::milliseconds;

const MonotonicTime t0 = MonotonicTime{} + std::chrono::seconds(100);

Emulator three_motors() {
  std::vector<MotorSetup> setups;
  for (rs::MotorId id : {1, 2, 3}) {
    MotorSetup s;
    s.id = id;
    s.ranges = *rs::find_model("RS05");
    setups.push_back(s);
  }
  return Emulator(setups, t0);
}

TEST(Emulator, HoldsAReplyUntilItIsDue) {
  Emulator emulator = three_motors();
  emulator.on_frame(rs::encode_stop(0xFD, 2), t0);
  EXPECT_TRUE(emulator.take_due(t0 + microseconds(199)).empty());
  const auto due = emulator.take_due(t0 + microseconds(200));
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(due[0].id, 0x020002FDu);
  EXPECT_TRUE(emulator.take_due(t0 + milliseconds(5)).empty());
}

TEST(Emulator, SendsRepliesInDueOrderNotArrivalOrder) {
  Emulator emulator = three_motors();
  emulator.on_frame(rs::encode_enable(0xFD, 1), t0);                    // due at +1.5 ms
  emulator.on_frame(rs::encode_stop(0xFD, 3), t0 + microseconds(100));  // due at +0.3 ms
  const auto due = emulator.take_due(t0 + milliseconds(2));
  ASSERT_EQ(due.size(), 2u);
  EXPECT_EQ(due[0].id, 0x020003FDu);
  EXPECT_EQ(due[1].id, 0x028001FDu);
}

TEST(Emulator, WakesForTheNextDueReply) {
  Emulator emulator = three_motors();
  emulator.on_frame(rs::encode_stop(0xFD, 1), t0);
  EXPECT_EQ(emulator.next_wake(t0), t0 + microseconds(200));
}

TEST(Emulator, RejectsAnInjectionForAMotorItDoesNotHave) {
  Emulator emulator = three_motors();
  const auto result = emulator.inject(*parse_injection("silent 9"), t0);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, InjectionErrc::kNoSuchMotor);
  EXPECT_EQ(result.error().message(), "no emulated motor 9");
}

TEST(Emulator, AppliesAnInjectionForAllToEveryMotor) {
  Emulator emulator = three_motors();
  ASSERT_TRUE(emulator.inject(*parse_injection("silent all"), t0).has_value());
  for (rs::MotorId id : {1, 2, 3}) emulator.on_frame(rs::encode_device_id_request(0xFD, id), t0);
  EXPECT_TRUE(emulator.take_due(t0 + milliseconds(10)).empty());
}

}  // namespace
}  // namespace bytewrist::emu
