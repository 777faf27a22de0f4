// The emulated drive, frame by frame through the shared codec, on a fake timeline (no bus, no
// clock).
#include "bytewrist/emu/emulated_motor.hpp"

#include <gtest/gtest.h>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/position_field.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::emu {
namespace {

namespace rs = robstride;
using std::chrono::microseconds;
using std::chrono::milliseconds;

const rs::ModelRanges kRs05 = *rs::find_model("RS05");
const MonotonicTime t0 = MonotonicTime{} + std::chrono::seconds(100);

struct Drive {
  EmulatedMotor motor;
  std::vector<Outgoing> out;

  explicit Drive(rs::MotorId id = 1) : motor(setup(id), t0) {}
  explicit Drive(const MotorSetup& s) : motor(s, t0) {}
  static MotorSetup setup(rs::MotorId id) {
    MotorSetup s;
    s.id = id;
    s.ranges = kRs05;
    return s;
  }
  std::vector<Outgoing> send(const CanFrame& frame, MonotonicTime at) {
    out.clear();
    motor.on_frame(frame, at, out);
    return out;
  }
  std::vector<Outgoing> tick(MonotonicTime at) {
    out.clear();
    motor.tick(at, out);
    return out;
  }
  std::vector<Outgoing> inject(const std::string& line, MonotonicTime at) {
    out.clear();
    motor.inject(*parse_injection(line), at, out);
    return out;
  }
};

rs::Message decode(const Outgoing& o) {
  auto message = rs::decode(o.frame, rs::Direction::motor_to_host, kRs05);
  EXPECT_TRUE(message.has_value());
  return *message;
}

rs::Feedback status_of(const Outgoing& o) {
  const rs::Message message = decode(o);
  EXPECT_TRUE(std::holds_alternative<rs::Feedback>(message));
  return std::get<rs::Feedback>(message);
}

CanFrame write_u32(std::uint16_t index, std::uint32_t value) {
  return *rs::encode_write_param(0xFD, 1, index, rs::ParamValue{value});
}

CanFrame operation(double position, double kp, double kd, rs::MotorId id = 1) {
  rs::OperationCommand command;
  command.position = position;
  command.kp = kp;
  command.kd = kd;
  return rs::encode_operation_control(id, command, kRs05)->frame;
}

TEST(EmulatedMotor, AnswersADeviceIdRequestWithItsUidToTheReplyMarker) {
  Drive drive;
  const auto out = drive.send(rs::encode_device_id_request(0xFD, 1), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame.id, 0x000001FEu);
  EXPECT_EQ(out[0].due, t0 + microseconds(150));
  const auto reply = std::get<rs::DeviceIdReply>(decode(out[0]));
  EXPECT_EQ(reply.uid, drive.motor.uid());
}

TEST(EmulatedMotor, AnswersAnEnableWithOneRunStatusAfterTheEnableDelay) {
  Drive drive;
  const auto out = drive.send(rs::encode_enable(0xFD, 1), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].due, t0 + microseconds(1500));
  EXPECT_EQ(status_of(out[0]).mode, rs::MotorMode::run);
  EXPECT_EQ(out[0].frame.id & 0xFFFF, 0x01FDu);
}

TEST(EmulatedMotor, RepliesToTheHostIdOfTheRequest) {
  Drive drive;
  const auto out = drive.send(rs::encode_enable(0xAA, 1), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(status_of(out[0]).host, 0xAA);
}

TEST(EmulatedMotor, AnswersOperationControlInResetWithAResetStatusAndDoesNotMove) {
  Drive drive;
  const auto out = drive.send(operation(1.0, 50, 1), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(status_of(out[0]).mode, rs::MotorMode::reset);
  drive.tick(t0 + milliseconds(200));
  EXPECT_EQ(drive.motor.state().position, 0.0);
}

TEST(EmulatedMotor, MovesTowardThePositionSetpointWhenEnabled) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  drive.send(operation(0.5, 20, 0.4), t0 + milliseconds(2));
  drive.tick(t0 + milliseconds(500));
  EXPECT_NEAR(drive.motor.state().position, 0.5, 0.01);
}

TEST(EmulatedMotor, StaysPutWhileJammedAndMovesOnceTheJamIsCleared) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  drive.inject("jam 1", t0 + milliseconds(1));
  drive.send(operation(0.5, 20, 0.4), t0 + milliseconds(2));
  drive.tick(t0 + milliseconds(500));
  EXPECT_EQ(drive.motor.state().position, 0.0);
  EXPECT_GT(std::abs(drive.motor.state().torque), 5.0);  // it pushes, at its torque limit
  drive.inject("clear 1", t0 + milliseconds(501));
  drive.send(operation(0.5, 20, 0.4), t0 + milliseconds(502));
  drive.tick(t0 + milliseconds(1000));
  EXPECT_NEAR(drive.motor.state().position, 0.5, 0.01);
}

TEST(EmulatedMotor, EncodesItsVelocityWithItsOwnRangeWhenScaled) {
  // A drive whose velocity range is 0.66 of the model's: decoded with the model's range, its
  // reported velocity is its true velocity / 0.66, while its position stays right.
  MotorSetup setup = Drive::setup(1);
  setup.velocity_scale = 0.66;
  Drive drive;
  Drive scaled(setup);
  for (Drive* d : {&drive, &scaled}) {
    d->send(rs::encode_enable(0xFD, 1), t0);
    d->send(operation(0.5, 20, 0.4), t0 + milliseconds(2));
  }
  const auto at = t0 + milliseconds(40);
  const rs::Feedback normal = status_of(drive.send(operation(0.5, 20, 0.4), at)[0]);
  const rs::Feedback off = status_of(scaled.send(operation(0.5, 20, 0.4), at)[0]);
  ASSERT_GT(std::abs(normal.velocity), 0.5);
  EXPECT_NEAR(off.velocity, normal.velocity / 0.66, 0.01 * std::abs(normal.velocity));
  EXPECT_NEAR(off.position, normal.position, 1e-3);
}

TEST(EmulatedMotor, AnswersAStopWithAResetStatus) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  const auto out = drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(5));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(status_of(out[0]).mode, rs::MotorMode::reset);
  EXPECT_EQ(out[0].due, t0 + milliseconds(5) + microseconds(200));
}

TEST(EmulatedMotor, AnswersAReadOfAnUnknownIndexWithStatusOneAndAZeroPayload) {
  Drive drive;
  const auto out = drive.send(rs::encode_read_param(0xFD, 1, 0x1234), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame.id, 0x110101FDu);
  EXPECT_EQ(out[0].frame.data, (std::array<std::uint8_t, 8>{}));
}

TEST(EmulatedMotor, ReadsBackAWrittenParameter) {
  Drive drive;
  const auto write = drive.send(write_u32(rs::param::canTimeout, 2000), t0);
  ASSERT_EQ(write.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<rs::Feedback>(decode(write[0])));
  const auto read =
      drive.send(rs::encode_read_param(0xFD, 1, rs::param::canTimeout), t0 + milliseconds(1));
  ASSERT_EQ(read.size(), 1u);
  const auto reply = std::get<rs::ReadParamReply>(decode(read[0]));
  EXPECT_TRUE(reply.ok);
  ASSERT_TRUE(reply.value.has_value());
  EXPECT_EQ(std::get<std::uint32_t>(*reply.value), 2000u);
}

TEST(EmulatedMotor, ReportsItsPositionAsMechPos) {
  Drive drive;
  drive.inject("position 1 0.25", t0);
  const auto read =
      drive.send(rs::encode_read_param(0xFD, 1, rs::param::mechPos), t0 + milliseconds(1));
  const auto reply = std::get<rs::ReadParamReply>(decode(read[0]));
  EXPECT_FLOAT_EQ(std::get<float>(*reply.value), 0.25f);
}

TEST(EmulatedMotor, DropsToResetWhenNoFrameArrivesWithinCanTimeout) {
  Drive drive;
  drive.send(write_u32(rs::param::canTimeout, 200), t0);  // 200 · 50 µs = 10 ms
  drive.send(rs::encode_enable(0xFD, 1), t0);
  drive.tick(t0 + milliseconds(9));
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::run);
  drive.tick(t0 + milliseconds(11));
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::reset);
}

TEST(EmulatedMotor, StaysEnabledWithoutCanTimeout) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  drive.tick(t0 + std::chrono::seconds(5));
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::run);
}

TEST(EmulatedMotor, SendsActiveReportsEveryEpscanPeriod) {
  Drive drive;
  const auto on = drive.send(rs::encode_set_active_report(0xFD, 1, true), t0);
  ASSERT_EQ(on.size(), 1u);
  EXPECT_FALSE(status_of(on[0]).active_report);
  EXPECT_TRUE(drive.tick(t0 + milliseconds(9)).empty());
  const auto first = drive.tick(t0 + milliseconds(10));
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(status_of(first[0]).active_report);
  EXPECT_EQ(first[0].frame.id >> 24, 0x18u);
  EXPECT_TRUE(drive.tick(t0 + milliseconds(19)).empty());
  EXPECT_EQ(drive.tick(t0 + milliseconds(20)).size(), 1u);
}

// The maker's sample program sends 08 in the free byte 7 of the report request.
TEST(EmulatedMotor, StartsReportsOnARequestWithByte7Set) {
  Drive drive;
  CanFrame request = rs::encode_set_active_report(0xFD, 1, true);
  request.data[7] = 0x08;
  ASSERT_EQ(drive.send(request, t0).size(), 1u);
  EXPECT_TRUE(drive.motor.active_report());
  const auto first = drive.tick(t0 + milliseconds(10));
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(status_of(first[0]).active_report);
}

TEST(EmulatedMotor, StopsReportingWhenActiveReportIsSwitchedOff) {
  Drive drive;
  drive.send(rs::encode_set_active_report(0xFD, 1, true), t0);
  drive.send(rs::encode_set_active_report(0xFD, 1, false), t0 + milliseconds(1));
  EXPECT_TRUE(drive.tick(t0 + milliseconds(50)).empty());
}

TEST(EmulatedMotor, IgnoresAFrameForAnotherMotor) {
  Drive drive;
  EXPECT_TRUE(drive.send(rs::encode_enable(0xFD, 2), t0).empty());
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::reset);
}

TEST(EmulatedMotor, IgnoresAStandardFrame) {
  Drive drive;
  CanFrame mit_enable;
  mit_enable.extended = false;
  mit_enable.id = 0x001;
  mit_enable.data = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC};
  EXPECT_TRUE(drive.send(mit_enable, t0).empty());
}

TEST(EmulatedMotor, AnswersNothingWhenSilent) {
  Drive drive;
  drive.inject("silent 1", t0);
  EXPECT_TRUE(drive.send(rs::encode_device_id_request(0xFD, 1), t0).empty());
  drive.inject("silent 1 off", t0);
  EXPECT_EQ(drive.send(rs::encode_device_id_request(0xFD, 1), t0).size(), 1u);
}

TEST(EmulatedMotor, DelaysEveryReplyWhenLate) {
  Drive drive;
  drive.inject("late 1 5ms", t0);
  const auto out = drive.send(rs::encode_stop(0xFD, 1), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].due, t0 + microseconds(200) + milliseconds(5));
}

TEST(EmulatedMotor, KeepsJitteredRepliesWithinTheJitterBound) {
  Drive drive;
  drive.inject("jitter 1 3ms", t0);
  for (int i = 0; i < 50; ++i) {
    const auto out = drive.send(rs::encode_stop(0xFD, 1), t0);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_GE(out[0].due, t0 + microseconds(200));
    EXPECT_LE(out[0].due, t0 + microseconds(200) + milliseconds(3));
  }
}

TEST(EmulatedMotor, DropsEveryReplyAtDropFractionOne) {
  Drive drive;
  drive.inject("drop 1 1", t0);
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(drive.send(rs::encode_stop(0xFD, 1), t0).empty());
}

TEST(EmulatedMotor, DropsSomeButNotAllRepliesAtDropFractionOneHalf) {
  Drive drive;
  drive.inject("drop 1 0.5", t0);
  int answered = 0;
  for (int i = 0; i < 200; ++i) answered += !drive.send(rs::encode_stop(0xFD, 1), t0).empty();
  EXPECT_GT(answered, 50);
  EXPECT_LT(answered, 150);
}

TEST(EmulatedMotor, ShowsAnInjectedFaultInTheStatusAndReportsItAsType21) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  const auto report = drive.inject("fault 1 over_current", t0 + milliseconds(1));
  ASSERT_EQ(report.size(), 1u);
  EXPECT_EQ(report[0].frame.id >> 24, 21u);
  const auto out = drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(2));
  const auto status = status_of(out[0]);
  EXPECT_EQ(status.faults, rs::status_fault::over_current);
  EXPECT_EQ(status.mode, rs::MotorMode::reset);
}

TEST(EmulatedMotor, RefusesToEnableWithALatchedFault) {
  Drive drive;
  drive.inject("fault 1 encoder", t0);
  const auto out = drive.send(rs::encode_enable(0xFD, 1), t0 + milliseconds(1));
  EXPECT_EQ(status_of(out[0]).mode, rs::MotorMode::reset);
  EXPECT_EQ(status_of(out[0]).faults, rs::status_fault::magnetic_encoder);
}

TEST(EmulatedMotor, ClearsALatchedFaultOnAClearFaultStop) {
  Drive drive;
  drive.inject("fault 1 over_temperature", t0);
  const auto out = drive.send(rs::encode_stop(0xFD, 1, true), t0 + milliseconds(1));
  EXPECT_EQ(status_of(out[0]).faults, 0);
}

TEST(EmulatedMotor, RaisesUnderVoltageAgainAfterAClearUntilTheInjectionIsCleared) {
  Drive drive;
  drive.inject("fault 1 under_voltage", t0);
  drive.send(rs::encode_stop(0xFD, 1, true), t0 + milliseconds(1));
  drive.tick(t0 + milliseconds(2));
  EXPECT_EQ(drive.motor.faults(), rs::status_fault::under_voltage);
  drive.inject("clear 1", t0 + milliseconds(3));
  drive.send(rs::encode_stop(0xFD, 1, true), t0 + milliseconds(4));
  drive.tick(t0 + milliseconds(5));
  EXPECT_EQ(drive.motor.faults(), 0);
}

TEST(EmulatedMotor, LeavesRunModeWithoutAFaultOnAResetInjectionAndEnablesAgain) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  ASSERT_EQ(drive.motor.mode(), rs::MotorMode::run);
  EXPECT_TRUE(drive.inject("reset 1", t0 + milliseconds(1)).empty());  // no type 21: no fault
  const auto out = drive.send(operation(0.0, 20.0, 0.4), t0 + milliseconds(2));
  EXPECT_EQ(status_of(out[0]).mode, rs::MotorMode::reset);
  EXPECT_EQ(status_of(out[0]).faults, 0);
  drive.send(rs::encode_enable(0xFD, 1), t0 + milliseconds(3));
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::run);
}

TEST(EmulatedMotor, IgnoresPrivateProtocolFramesInMitProtocol) {
  Drive drive;
  drive.inject("protocol 1 mit", t0);
  EXPECT_TRUE(drive.send(rs::encode_enable(0xFD, 1), t0).empty());
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::reset);
}

TEST(EmulatedMotor, GoesSilentForTheBlackoutHalfASecondAfterASetZero) {
  Drive drive;
  drive.inject("blackout-after-zero on", t0);
  drive.send(rs::encode_set_zero(0xFD, 1), t0);
  EXPECT_EQ(drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(500)).size(), 1u);
  EXPECT_TRUE(drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(570)).empty());
  EXPECT_EQ(drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(620)).size(), 1u);
}

TEST(EmulatedMotor, HasNoBlackoutAfterASetZeroUnlessAskedFor) {
  Drive drive;
  drive.send(rs::encode_set_zero(0xFD, 1), t0);
  EXPECT_EQ(drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(570)).size(), 1u);
}

TEST(EmulatedMotor, ReportsPositionZeroAfterASetZero) {
  Drive drive;
  drive.inject("position 1 0.3", t0);
  const auto out = drive.send(rs::encode_set_zero(0xFD, 1), t0 + milliseconds(1));
  EXPECT_NEAR(status_of(out[0]).position, 0.0, 1e-3);
}

TEST(EmulatedMotor, ShowsAnInjectedStartPositionInItsStatus) {
  Drive drive;
  drive.inject("position 1 0.3", t0);
  const auto out = drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(1));
  EXPECT_NEAR(status_of(out[0]).position, 0.3, 1e-3);
}

// The drive's position field wraps past ±4π (position_field.hpp); the shaft turns on.
const double kPeriod = rs::position_field_period(kRs05);

TEST(EmulatedMotor, WrapsItsReportedPositionPastPlusFourPiWhileTheShaftTurnsOn) {
  Drive drive;
  drive.inject("position 1 13.07", t0);
  const auto out = drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(1));
  EXPECT_NEAR(status_of(out[0]).position, 13.07 - kPeriod, 1e-3);
  EXPECT_EQ(drive.motor.state().position, 13.07);
}

TEST(EmulatedMotor, WrapsItsReportedPositionPastMinusFourPi) {
  Drive drive;
  drive.inject("position 1 -13.0", t0);
  const auto out = drive.send(rs::encode_stop(0xFD, 1), t0 + milliseconds(1));
  EXPECT_NEAR(status_of(out[0]).position, -13.0 + kPeriod, 1e-3);
}

TEST(EmulatedMotor, WrapsThePositionOfItsActiveReports) {
  Drive drive;
  drive.inject("position 1 18.3", t0);
  drive.send(rs::encode_set_active_report(0xFD, 1, true), t0);
  const auto report = drive.tick(t0 + milliseconds(10));
  ASSERT_EQ(report.size(), 1u);
  EXPECT_TRUE(status_of(report[0]).active_report);
  EXPECT_NEAR(status_of(report[0]).position, 18.3 - kPeriod, 1e-3);
}

TEST(EmulatedMotor, ReportsMechPosWrappedLikeItsStatus) {
  Drive drive;
  drive.inject("position 1 18.3", t0);
  const auto read =
      drive.send(rs::encode_read_param(0xFD, 1, rs::param::mechPos), t0 + milliseconds(1));
  const auto reply = std::get<rs::ReadParamReply>(decode(read[0]));
  EXPECT_NEAR(std::get<float>(*reply.value), 18.3 - kPeriod, 1e-5);
}

TEST(EmulatedMotor, DrivesItsShaftByTheMultiTurnPositionBackAcrossTheWrap) {
  // Beyond +4π and commanded to 12.4: the law pulls the shaft back across the wrap (not a period
  // away), and the status reads 12.4 again.
  Drive drive;
  drive.inject("position 1 12.8", t0);
  drive.send(rs::encode_enable(0xFD, 1), t0);
  drive.send(operation(12.4, 20, 0.4), t0 + milliseconds(2));
  drive.tick(t0 + milliseconds(500));
  EXPECT_NEAR(drive.motor.state().position, 12.4, 0.01);
  const auto out = drive.send(operation(12.4, 20, 0.4), t0 + milliseconds(501));
  EXPECT_NEAR(status_of(out[0]).position, 12.4, 0.01);
}

TEST(EmulatedMotor, LatchesOverTemperatureWhenTheWindingPassesTheThreshold) {
  Drive drive;
  drive.send(rs::encode_enable(0xFD, 1), t0);
  drive.inject("temperature 1 136", t0 + milliseconds(1));
  const auto out = drive.tick(t0 + milliseconds(2));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame.id >> 24, 21u);
  EXPECT_EQ(drive.motor.faults(), rs::status_fault::over_temperature);
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::reset);
}

TEST(EmulatedMotor, AnswersTheSetCanIdFromItsNewId) {
  Drive drive;
  const auto out = drive.send(*rs::encode_set_can_id(0xFD, 1, 9), t0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame.id, 0x000009FEu);
  EXPECT_EQ(drive.motor.id(), 9);
}

TEST(EmulatedMotor, APowerCycleKeepsOnlyWhatTheLastSaveStored) {
  using std::chrono::milliseconds;
  Drive drive(0x7F);
  drive.inject("position 127 0.4", t0);
  drive.send(rs::encode_set_zero(0xFD, 0x7F), t0);  // the zero, then saved
  drive.send(rs::encode_save(0xFD, 0x7F), t0 + milliseconds(1));
  EXPECT_EQ(drive.motor.saves(), 1u);
  drive.send(*rs::encode_set_can_id(0xFD, 0x7F, 2), t0 + milliseconds(2));  // not saved
  drive.send(
      *rs::encode_write_param(0xFD, 2, rs::param::canTimeout, rs::ParamValue{std::uint32_t{20000}}),
      t0 + milliseconds(3));
  drive.inject("position 2 -0.3", t0 + milliseconds(4));
  drive.send(rs::encode_set_zero(0xFD, 2), t0 + milliseconds(5));  // not saved
  EXPECT_EQ(drive.motor.id(), 2);
  EXPECT_NEAR(drive.motor.shaft_angle(), 0.1, 1e-9);

  drive.inject("power_cycle all", t0 + milliseconds(6));
  EXPECT_EQ(drive.motor.id(), 0x7F);                      // the unsaved ID is lost
  EXPECT_NEAR(drive.motor.state().position, -0.3, 1e-9);  // and the unsaved zero
  EXPECT_NEAR(drive.motor.shaft_angle(), 0.1, 1e-9);      // the shaft stays where it is
  EXPECT_EQ(drive.motor.flash().params.at(rs::param::canTimeout), rs::ParamValue{std::uint32_t{0}});
  const auto read = drive.send(rs::encode_read_param(0xFD, 0x7F, rs::host_param::mechOffset),
                               t0 + milliseconds(7));
  ASSERT_EQ(read.size(), 1u);
  const auto reply = std::get<rs::ReadParamReply>(decode(read[0]));
  EXPECT_TRUE(reply.ok);
  EXPECT_EQ(reply.raw, rs::encode_param_value(0.4f));  // the saved zero's shaft angle
}

TEST(EmulatedMotor, APowerCycleOfADriveThatKeepsNoZeroMovesItsZeroToWhereItStands) {
  using std::chrono::milliseconds;
  MotorSetup setup = Drive::setup(1);
  setup.keeps_zero = false;  // the config's zero_stored: false
  Drive drive(setup);
  drive.inject("position 1 0.4", t0);
  drive.send(rs::encode_set_zero(0xFD, 1), t0);  // even a saved zero is not kept
  drive.send(rs::encode_save(0xFD, 1), t0 + milliseconds(1));
  drive.inject("position 1 0.25", t0 + milliseconds(2));
  drive.send(rs::encode_enable(0xFD, 1), t0 + milliseconds(3));
  drive.inject("power_cycle 1", t0 + milliseconds(4));
  EXPECT_EQ(drive.motor.mode(), rs::MotorMode::reset);
  EXPECT_NEAR(drive.motor.state().position, 0.0, 1e-9);  // it reads 0 where it stands
  EXPECT_NEAR(drive.motor.shaft_angle(), 0.65, 1e-9);
}

TEST(EmulatedMotor, StartsFromAKeptFlashWithItsIdZeroAndParameters) {
  MotorSetup setup = Drive::setup(0x7F);
  DriveFlash flash;
  flash.id = 3;
  flash.zero_offset = 0.5;
  flash.params[rs::param::canTimeout] = std::uint32_t{4000};
  setup.flash = flash;
  setup.shaft_angle = 0.7;
  Drive drive(setup);
  EXPECT_EQ(drive.motor.id(), 3);
  EXPECT_NEAR(drive.motor.state().position, 0.2, 1e-9);
  EXPECT_EQ(drive.motor.flash().params.at(rs::param::canTimeout),
            rs::ParamValue{std::uint32_t{4000}});
}

TEST(EmulatedMotor, InTheMitProtocolAnswersOnlyAnMitStop) {
  Drive drive;
  drive.inject("protocol 1 mit", t0);
  EXPECT_TRUE(drive.send(rs::encode_device_id_request(0xFD, 1), t0).empty());
  CanFrame stop;
  stop.extended = false;
  stop.id = 1;
  stop.data = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
  const auto answer = drive.send(stop, t0);
  ASSERT_EQ(answer.size(), 1u);
  EXPECT_FALSE(answer[0].frame.extended);
  EXPECT_EQ(answer[0].frame.id, 0xFDu);   // response 1: the host's ID
  EXPECT_EQ(answer[0].frame.data[0], 1);  // the motor's
}

}  // namespace
}  // namespace bytewrist::emu
