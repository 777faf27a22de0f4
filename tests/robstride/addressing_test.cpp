// Who a frame is for: the emulator takes only requests to its own ID, the controller only replies
// to its host ID from motors it drives.
#include <gtest/gtest.h>

#include <array>

#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

using test::frame;
using test::rs03;

std::array<BusMotor, 3> wrist_motors() {
  const ModelRanges rs05 = *find_model("RS05");
  return {BusMotor{1, rs05}, BusMotor{2, rs05}, BusMotor{3, rs03()}};
}

TEST(Addressing, EmulatorTakesARequestToItsOwnId) {
  const auto decoded = decode_request(frame("0300FD01#0000000000000000"), 0x01, rs03());
  ASSERT_TRUE(decoded.has_value());
  EXPECT_TRUE(std::holds_alternative<Enable>(*decoded));
}

TEST(Addressing, EmulatorIgnoresARequestToAnotherMotor) {
  const auto decoded = decode_request(frame("0300FD01#0000000000000000"), 0x02, rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::not_addressed_to_us);
}

TEST(Addressing, EmulatorReportsAnotherMotorsStatusAsWrongDirection) {
  const auto decoded = decode_request(frame("028002FD#7FFF7FDA803100F0"), 0x01, rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::wrong_direction);
}

// What another controller sends the wrist's motors: commands name the motor in bits 0-7.
TEST(Addressing, NamesTheMotorACommandFrameCommandsWhoeverSentIt) {
  EXPECT_EQ(commanded_motor(frame("017FFF02#80007FFF0A3D147A")), MotorId{2});  // operation
  EXPECT_EQ(commanded_motor(frame("0300FE02#0000000000000000")), MotorId{2});  // enable, host FE
  EXPECT_EQ(commanded_motor(frame("0400AA03#0000000000000000")), MotorId{3});  // stop
  EXPECT_EQ(commanded_motor(frame("12000701#0570000000000000")), MotorId{1});  // write run_mode
}

TEST(Addressing, NamesNoMotorForRepliesReadsAndStandardFrames) {
  EXPECT_FALSE(commanded_motor(frame("028002FD#7FFF7FDA803100F0")));  // a status reply
  EXPECT_FALSE(commanded_motor(frame("1100AA02#0570000000000000")));  // another host's read
  EXPECT_FALSE(commanded_motor(frame("0000FD02#0000000000000000")));  // a device-ID request
  EXPECT_FALSE(commanded_motor(frame("1800FD02#0102030405060100")));  // a report setting
  CanFrame standard{};
  standard.id = 0x103;
  EXPECT_FALSE(commanded_motor(standard));
}

TEST(Addressing, EmulatorChecksTheAddressBeforeThePayload) {
  // A malformed stop to motor 1 is simply not motor 2's business.
  const auto decoded = decode_request(frame("0400FD01#0900000000000000"), 0x02, rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::not_addressed_to_us);
}

TEST(Addressing, ControllerDecodesAReplyWithTheSendingMotorsModel) {
  const auto motors = wrist_motors();
  // The same bytes mean different torques for motor 3 (RS03, ±60 N·m) and motor 1 (RS05, ±5.5).
  const auto from3 = decode_reply(frame("028003FD#7E2875107D9900E6"), 0xFD, motors);
  const auto from1 = decode_reply(frame("028001FD#7E2875107D9900E6"), 0xFD, motors);
  ASSERT_TRUE(from3.has_value());
  ASSERT_TRUE(from1.has_value());
  EXPECT_NEAR(std::get<Feedback>(*from3).torque, -1.125, 0.0005);
  EXPECT_NEAR(std::get<Feedback>(*from1).torque, -1.125 * 5.5 / 60.0, 0.0005);
}

// After host 0xAA read one of motor 1's parameters, motor 1 answers this host's type-1 commands
// to 0xAA: the status is still motor 1's.
TEST(Addressing, ControllerTakesItsMotorsStatusAddressedToAnotherHost) {
  const auto motors = wrist_motors();
  const auto decoded = decode_reply(frame("028001AA#7FFF7FDA803100F0"), 0xFD, motors);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(motor_of(*decoded), 1);
  EXPECT_TRUE(std::holds_alternative<Feedback>(*decoded));
}

TEST(Addressing, ControllerIgnoresAnotherHostsReadFaultAndVersionReplies) {
  const auto motors = wrist_motors();
  // A read reply, a fault report, a firmware-version reply (type 2, `00 C4 56 …`).
  for (const char* text :
       {"110001AA#0570000000000000", "150001AA#0100000000000000", "028001AA#00C4560001020300"}) {
    const auto decoded = decode_reply(frame(text), 0xFD, motors);
    ASSERT_FALSE(decoded.has_value()) << text;
    EXPECT_EQ(decoded.error().kind, DecodeErrorKind::not_addressed_to_us) << text;
  }
}

TEST(Addressing, ControllerRejectsAReplyFromAMotorItDoesNotDrive) {
  const auto motors = wrist_motors();
  const auto decoded = decode_reply(frame("028009FD#7FFF7FDA803100F0"), 0xFD, motors);
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::unexpected_motor);
}

TEST(Addressing, ControllerTakesADeviceIdReplyAddressedToFE) {
  const auto motors = wrist_motors();
  const auto decoded = decode_reply(frame("000002FE#457B30020C323817"), 0xFD, motors);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(std::get<DeviceIdReply>(*decoded).motor, 2);
}

TEST(Addressing, ControllerIgnoresAnotherHostsRequestsOnTheBus) {
  const auto motors = wrist_motors();
  for (const char* text :
       {"0000FD01#0000000000000000", "1100FD01#1970000000000000", "1800FD01#0102030405060100"}) {
    const auto decoded = decode_reply(frame(text), 0xFD, motors);
    ASSERT_FALSE(decoded.has_value()) << text;
    EXPECT_EQ(decoded.error().kind, DecodeErrorKind::not_addressed_to_us) << text;
  }
}

TEST(Addressing, ControllerReportsAnOperationControlAsWrongDirection) {
  const auto motors = wrist_motors();
  const auto decoded = decode_reply(frame("017FFF01#7FFF7FFF00000000"), 0xFD, motors);
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::wrong_direction);
}

TEST(Addressing, ToolsTellTheTwoDirectionsOfTypes0And17And24Apart) {
  EXPECT_TRUE(
      std::holds_alternative<DeviceIdRequest>(*decode(frame("0000FD01#0000000000000000"), rs03())));
  EXPECT_TRUE(
      std::holds_alternative<DeviceIdReply>(*decode(frame("000001FE#457B30020C323817"), rs03())));
  EXPECT_TRUE(
      std::holds_alternative<ReadParam>(*decode(frame("1100FD7F#1E70000000000000"), rs03())));
  EXPECT_TRUE(
      std::holds_alternative<ReadParamReply>(*decode(frame("11007FFD#1E7000000000F041"), rs03())));
  EXPECT_TRUE(
      std::holds_alternative<SetActiveReport>(*decode(frame("1800FD0C#0102030405060100"), rs03())));
  EXPECT_TRUE(
      std::holds_alternative<Feedback>(*decode(frame("180001FD#7FFF80747FFF00F0"), rs03())));
}

TEST(Addressing, NamesEachMessagesMotorAndHost) {
  const auto control = *decode(frame("017FFF01#7FFF7FFF00000000"), rs03());
  EXPECT_EQ(motor_of(control), 0x01);
  EXPECT_FALSE(host_of(control).has_value());
  const auto status = *decode(frame("028001FD#7FFF7FDA803100F0"), rs03());
  EXPECT_EQ(motor_of(status), 0x01);
  EXPECT_EQ(host_of(status), std::optional<HostId>{0xFD});
  const auto uid = *decode(frame("000001FE#457B30020C323817"), rs03());
  EXPECT_FALSE(host_of(uid).has_value());
}

}  // namespace
}  // namespace bytewrist::robstride
