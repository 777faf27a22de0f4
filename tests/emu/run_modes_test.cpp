// The emulated drive in run modes 1, 2, 3 and 5, frame by frame in the manuals' sequences
// (docs/robstride-protocol.md §6): run_mode, enable, the mode's parameters; the motion read back
// with type 17 (mechPos, mechVel, iqf) and the status. Fake timeline, no bus.
#include <gtest/gtest.h>

#include <cstring>

#include "bytewrist/emu/emulated_motor.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::emu {
namespace {

namespace rs = robstride;
using std::chrono::milliseconds;

const rs::ModelRanges kRs05 = *rs::find_model("RS05");
const MonotonicTime t0 = MonotonicTime{} + std::chrono::seconds(100);

MotorSetup rs05() {
  MotorSetup s;
  s.id = 1;
  s.ranges = kRs05;
  return s;
}

struct Drive {
  EmulatedMotor motor{rs05(), t0};
  MonotonicTime now = t0;
  std::vector<Outgoing> out;

  std::vector<Outgoing> send(const CanFrame& frame) {
    now += milliseconds(1);
    out.clear();
    motor.on_frame(frame, now, out);
    return out;
  }
  void write(std::uint16_t index, rs::ParamValue value) {
    ASSERT_EQ(send(*rs::encode_write_param(0xFD, 1, index, value)).size(), 1u);
  }
  void write(std::uint16_t index, float value) { write(index, rs::ParamValue{value}); }
  void run_mode(std::uint8_t mode) { write(rs::param::run_mode, rs::ParamValue{mode}); }
  void enable() { ASSERT_EQ(send(rs::encode_enable(0xFD, 1)).size(), 1u); }
  void wait(milliseconds span) {
    now += span;
    out.clear();
    motor.tick(now, out);
  }
  float read(std::uint16_t index) {
    const auto replies = send(rs::encode_read_param(0xFD, 1, index));
    EXPECT_EQ(replies.size(), 1u);
    const auto reply = rs::decode(replies.at(0).frame, rs::Direction::motor_to_host, kRs05);
    const auto& answer = std::get<rs::ReadParamReply>(*reply);
    EXPECT_TRUE(answer.ok);
    return std::get<float>(*answer.value);
  }
  rs::Feedback status() {  // a stop would end the mode: ask with a harmless save
    const auto replies = send(rs::encode_save(0xFD, 1));
    return std::get<rs::Feedback>(
        *rs::decode(replies.at(0).frame, rs::Direction::motor_to_host, kRs05));
  }
};

TEST(RunModes, CyclicPositionFollowsTheManualsSequenceToLocRef) {
  Drive drive;
  drive.run_mode(5);
  drive.enable();
  drive.write(rs::param::limit_spd, 2.0f);
  drive.write(rs::param::loc_ref, 1.5f);
  double peak = 0;
  for (int i = 0; i < 200; ++i) {  // 2 s in 10 ms ticks
    drive.wait(milliseconds(10));
    peak = std::max(peak, std::abs(drive.motor.state().velocity));
  }
  EXPECT_NEAR(drive.read(rs::param::mechPos), 1.5, 1e-3);
  EXPECT_LE(peak, 2.0);
  EXPECT_GT(peak, 1.99);
  const rs::Feedback status = drive.status();
  EXPECT_EQ(status.mode, rs::MotorMode::run);
  EXPECT_NEAR(status.position, 1.5, 2e-3);  // within a position code (0.4 mrad)
}

TEST(RunModes, VelocityFollowsTheManualsSequenceToSpdRef) {
  Drive drive;
  drive.run_mode(2);
  drive.enable();
  drive.write(rs::param::limit_cur, 5.0f);
  drive.write(rs::param::acc_rad, 10.0f);
  drive.write(rs::param::spd_ref, 4.0f);
  drive.wait(milliseconds(200));  // half way up the 0.4 s ramp
  EXPECT_LT(drive.read(rs::param::mechVel), 2.0);
  drive.wait(milliseconds(800));
  EXPECT_NEAR(drive.read(rs::param::mechVel), 4.0, 1e-3);
}

TEST(RunModes, CurrentFollowsTheManualsSequenceToIqRef) {
  Drive drive;
  drive.run_mode(3);
  drive.enable();
  drive.write(rs::param::iq_ref, 0.4f);
  drive.wait(milliseconds(100));
  EXPECT_NEAR(drive.read(rs::param::iqf), 0.4, 1e-6);
  EXPECT_NEAR(drive.status().torque, 0.4 * kTorqueConstant, 5.5 / 32767);
  EXPECT_GT(drive.motor.state().velocity, 1.0);
}

TEST(RunModes, ProfilePositionFollowsTheManualsSequenceToLocRef) {
  Drive drive;
  drive.run_mode(1);
  drive.enable();
  drive.write(rs::param::vel_max, 4.0f);
  drive.write(rs::param::acc_set, 8.0f);
  drive.write(rs::param::loc_ref, 3.0f);  // 1.25 s: 0.5 up, 0.25 at 4 rad/s, 0.5 down
  drive.wait(milliseconds(625));
  EXPECT_NEAR(drive.read(rs::param::mechVel), 4.0, 0.05);
  EXPECT_NEAR(drive.read(rs::param::mechPos), 1.5, 0.05);  // half way at half time
  drive.wait(milliseconds(1000));
  EXPECT_NEAR(drive.read(rs::param::mechPos), 3.0, 1e-3);
}

TEST(RunModes, ProfilePositionKeepsTheMovesSpeedWhenVelMaxChangesMidMove) {
  Drive drive;
  drive.run_mode(1);
  drive.enable();
  drive.write(rs::param::vel_max, 2.0f);
  drive.write(rs::param::acc_set, 20.0f);
  drive.write(rs::param::loc_ref, 3.0f);
  drive.wait(milliseconds(300));
  drive.write(rs::param::vel_max, 8.0f);  // taken by the next move, not this one
  drive.wait(milliseconds(500));
  EXPECT_NEAR(drive.read(rs::param::mechVel), 2.0, 0.01);
}

TEST(RunModes, ProfilePositionStopsUnderControlWhenVelMaxIsSetToZero) {
  Drive drive;
  drive.run_mode(1);
  drive.enable();
  drive.write(rs::param::vel_max, 4.0f);
  drive.write(rs::param::acc_set, 8.0f);
  drive.write(rs::param::loc_ref, 10.0f);
  drive.wait(milliseconds(1000));  // cruising at 4 rad/s
  const double at_stop = drive.motor.state().position;
  drive.write(rs::param::vel_max, 0.0f);
  drive.wait(milliseconds(1000));
  EXPECT_NEAR(drive.read(rs::param::mechVel), 0.0, 1e-3);
  EXPECT_NEAR(drive.motor.state().position - at_stop, 1.0, 0.02);  // v²/2a
}

TEST(RunModes, HoldsWhereItIsAfterTheEnableUntilTheTargetIsWritten) {
  Drive drive;
  drive.motor.inject(*parse_injection("position 1 0.3"), drive.now, drive.out);
  drive.run_mode(5);
  drive.write(rs::param::loc_ref, -1.0f);  // before the enable: the enable replaces it
  drive.enable();
  EXPECT_NEAR(drive.read(rs::param::loc_ref), 0.3, 1e-6);
  drive.wait(milliseconds(500));
  EXPECT_NEAR(drive.motor.state().position, 0.3, 1e-6);
}

TEST(RunModes, IgnoresOperationControlOutsideRunModeZero) {
  Drive drive;
  drive.run_mode(5);
  drive.enable();
  rs::OperationCommand command;
  command.position = 2.0;
  command.kp = 50;
  command.kd = 1;
  const auto replies = drive.send(rs::encode_operation_control(1, command, kRs05)->frame);
  ASSERT_EQ(replies.size(), 1u);  // answered, as every type 1
  drive.wait(milliseconds(500));
  EXPECT_NEAR(drive.motor.state().position, 0.0, 1e-6);
}

TEST(RunModes, RefusesARunModeChangeWhileEnabled) {
  Drive drive;
  drive.run_mode(2);
  drive.enable();
  drive.run_mode(0);
  EXPECT_EQ(drive.motor.run_mode(), RunMode::velocity);
  ASSERT_EQ(drive.send(rs::encode_stop(0xFD, 1)).size(), 1u);
  drive.run_mode(0);
  EXPECT_EQ(drive.motor.run_mode(), RunMode::operation);
}

TEST(RunModes, DoesNotMoveInAnUndocumentedRunMode) {
  Drive drive;
  drive.run_mode(4);
  drive.enable();
  EXPECT_FALSE(drive.motor.run_mode().has_value());
  drive.write(rs::param::iq_ref, 2.0f);
  drive.write(rs::param::spd_ref, 2.0f);
  drive.wait(milliseconds(200));
  EXPECT_EQ(drive.motor.state().velocity, 0.0);
}

TEST(RunModes, IgnoresASetZeroInProfilePosition) {
  Drive drive;
  drive.motor.inject(*parse_injection("position 1 0.3"), drive.now, drive.out);
  drive.run_mode(1);
  ASSERT_EQ(drive.send(rs::encode_set_zero(0xFD, 1)).size(), 1u);
  EXPECT_NEAR(drive.read(rs::param::mechPos), 0.3, 1e-6);
  drive.run_mode(5);
  ASSERT_EQ(drive.send(rs::encode_set_zero(0xFD, 1)).size(), 1u);
  EXPECT_NEAR(drive.read(rs::param::mechPos), 0.0, 1e-6);
}

TEST(RunModes, HoldsWrittenReferencesAndLimitsToTheModelsRanges) {
  Drive drive;
  drive.write(rs::param::spd_ref, 80.0f);  // RS05: ±50 rad/s
  EXPECT_EQ(drive.read(rs::param::spd_ref), 50.0f);
  drive.write(rs::param::iq_ref, -20.0f);  // ±11 A (5.5 N·m at 0.5 N·m/A)
  EXPECT_EQ(drive.read(rs::param::iq_ref), -11.0f);
  drive.write(rs::param::limit_spd, -1.0f);
  EXPECT_EQ(drive.read(rs::param::limit_spd), 0.0f);
}

}  // namespace
}  // namespace bytewrist::emu
