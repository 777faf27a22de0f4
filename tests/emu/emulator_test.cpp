// The set of motors on one bus and its queue of frames to send.
#include "bytewrist/emu/emulator.hpp"

#include <gtest/gtest.h>

#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::emu {
namespace {

namespace rs = robstride;
using std::chrono::microseconds;
using std::chrono::milliseconds;

const MonotonicTime t0 = MonotonicTime{} + std::chrono::seconds(100);

std::vector<MotorSetup> three_setups() {
  std::vector<MotorSetup> setups;
  for (rs::MotorId id : {1, 2, 3}) {
    MotorSetup s;
    s.id = id;
    s.ranges = *rs::find_model("RS05");
    setups.push_back(s);
  }
  return setups;
}

Emulator three_motors() {
  return Emulator(three_setups(), t0);
}

// The three motors of the shipped wrist (Table 1's geometry, nested stages) under the platform's
// load with this gravity.
Emulator loaded(const Eigen::Vector3d& gravity) {
  LoadParams params;
  params.gravity = gravity;
  const auto load = PlatformLoad::create(*kinematics::Kinematics::create(kinematics::Geometry{}),
                                         kinematics::ActuationMap::nested(), params);
  return Emulator(three_setups(), t0, *load);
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

// Without a load a motor is exactly its own MotorPhysics under the command it got, bit for bit.
TEST(Emulator, WithoutALoadAMotorMovesExactlyAsItsOwnPhysics) {
  Emulator emulator = three_motors();
  const rs::ModelRanges rs05 = *rs::find_model("RS05");
  const auto frame = rs::encode_operation_control(2, {0.5, 0.0, 20.0, 0.4, 0.0}, rs05)->frame;
  emulator.on_frame(rs::encode_enable(0xFD, 2), t0);
  emulator.on_frame(frame, t0);
  emulator.tick(t0 + std::chrono::seconds(1));
  const auto sent = std::get<rs::OperationControl>(*rs::decode_request(frame, 2, rs05)).command;
  MotorPhysics alone{PhysicsParams{}};
  alone.advance(10000, {sent.position, sent.velocity, sent.kp, sent.kd, sent.torque, rs05.torque});
  const MotorState& state = emulator.motors()[1].state();
  EXPECT_EQ(state.position, alone.state().position);
  EXPECT_EQ(state.velocity, alone.state().velocity);
  EXPECT_EQ(state.torque, alone.state().torque);
  EXPECT_EQ(state.temperature, alone.state().temperature);
  EXPECT_NEAR(state.position, 0.5, 0.002);
  EXPECT_FALSE(emulator.loaded_motion().has_value());
}

// On a horizontal arm gravity turns a wrist whose drives are off, home included.
TEST(Emulator, UnderTheLoadAWristWithItsDrivesOffIsPulledByGravity) {
  Emulator emulator = loaded({-9.81, 0, 0});
  emulator.tick(t0 + milliseconds(200));
  double moved = 0;
  for (const EmulatedMotor& motor : emulator.motors()) {
    moved = std::max(moved, std::abs(motor.state().position));
  }
  EXPECT_GT(moved, 0.05);
  ASSERT_TRUE(emulator.loaded_motion()->last().has_value());
  EXPECT_GT(std::abs(emulator.loaded_motion()->last()->fk.rpy[1]), 0.02);  // it pitched
  EXPECT_EQ(emulator.loaded_motion()->uncoupled_steps(), 0u);
}

// A run mode drives its motor under the load: velocity mode's speed loop holds its reference while
// the load couples the motor to the other two (in reset, held by their friction).
TEST(Emulator, UnderTheLoadARunModeStillDrivesItsMotor) {
  Emulator emulator = loaded({0, 0, 9.81});  // hanging: home is a stable rest
  MonotonicTime now = t0;
  const auto send = [&](const CanFrame& frame) {
    now += milliseconds(1);
    emulator.on_frame(frame, now);
  };
  send(*rs::encode_write_param(0xFD, 1, rs::param::run_mode, std::uint8_t{2}));
  send(rs::encode_enable(0xFD, 1));
  send(*rs::encode_write_param(0xFD, 1, rs::param::spd_ref, 1.0f));
  now += milliseconds(500);
  emulator.tick(now);
  const MotorState& driven = emulator.motors()[0].state();
  EXPECT_NEAR(driven.velocity, 1.0, 0.02);
  EXPECT_GT(driven.position, 0.4);
  EXPECT_NE(driven.torque, 0.0);
  EXPECT_EQ(emulator.loaded_motion()->uncoupled_steps(), 0u);
}

TEST(Emulator, RefusesTheLoadForOtherThanThreeMotors) {
  std::vector<MotorSetup> two = three_setups();
  two.pop_back();
  const auto load = PlatformLoad::create(*kinematics::Kinematics::create(kinematics::Geometry{}),
                                         kinematics::ActuationMap::nested(), LoadParams{});
  EXPECT_THROW(Emulator(two, t0, *load), std::invalid_argument);
}

}  // namespace
}  // namespace bytewrist::emu
