// The worked frames of docs/robstride-protocol.md §9, byte for byte, in both directions.
#include <gtest/gtest.h>

#include <string>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

using test::frame;
using test::rs03;

// ---- messages without physical quantities: exact equality both ways ----------------------------

struct ExactRow {
  std::string name;
  std::string text;
  Message message;
};

void PrintTo(const ExactRow& row, std::ostream* os) {
  *os << row.name << " " << row.text;
}

class ExactWorkedFrame : public ::testing::TestWithParam<ExactRow> {};

TEST_P(ExactWorkedFrame, EncodesToExactlyTheSpecBytes) {
  const auto encoded = encode(GetParam().message, rs03());
  ASSERT_TRUE(encoded.has_value()) << encoded.error().message();
  EXPECT_EQ(encoded->frame, frame(GetParam().text));
  EXPECT_FALSE(encoded->clamped);
}

TEST_P(ExactWorkedFrame, DecodesToTheSpecMessage) {
  const auto decoded = decode(frame(GetParam().text), rs03());
  ASSERT_TRUE(decoded.has_value()) << decoded.error().message();
  EXPECT_EQ(message_name(*decoded), message_name(GetParam().message));
  EXPECT_TRUE(*decoded == GetParam().message);
}

ParamBytes float_bytes(float f) {
  return encode_param_value(ParamValue{f});
}

const ExactRow kExactRows[] = {
    {"row01_get_device_id", "0000FD01#0000000000000000", DeviceIdRequest{0xFD, 0x01}},
    {"row02_device_id_reply", "000001FE#457B30020C323817",
     DeviceIdReply{0x01, {0x45, 0x7B, 0x30, 0x02, 0x0C, 0x32, 0x38, 0x17}}},
    {"row03_enable_motor_7F", "0300FD7F#0000000000000000", Enable{0xFD, 0x7F}},
    {"row04_enable_motor_1", "0300FD01#0000000000000000", Enable{0xFD, 0x01}},
    {"row10_write_run_mode_pp", "1200FD01#0570000001000000",
     WriteParam{0xFD, 0x01, 0x7005, {1, 0, 0, 0}, ParamValue{std::uint8_t{1}}}},
    {"row11_write_run_mode_host_AA", "1200AA7F#0570000001000000",
     WriteParam{0xAA, 0x7F, 0x7005, {1, 0, 0, 0}, ParamValue{std::uint8_t{1}}}},
    {"row12_write_spd_ref_zero", "1200FD01#0A70000000000000",
     WriteParam{0xFD, 0x01, 0x700A, {0, 0, 0, 0}, ParamValue{0.0f}}},
    {"row13_read_loc_kp", "1100FD7F#1E70000000000000", ReadParam{0xFD, 0x7F, 0x701E}},
    {"row13_read_loc_kp_reply", "11007FFD#1E7000000000F041",
     ReadParamReply{0x7F, 0xFD, 0x701E, true, float_bytes(30.0f), ParamValue{30.0f}}},
    {"row14_read_mech_pos", "1100FD01#1970000000000000", ReadParam{0xFD, 0x01, 0x7019}},
    {"row14_read_mech_pos_reply", "110001FD#19700000ABAA32B8",
     ReadParamReply{0x01,
                    0xFD,
                    0x7019,
                    true,
                    {0xAB, 0xAA, 0x32, 0xB8},
                    decode_param_value(ParamType::float32, {0xAB, 0xAA, 0x32, 0xB8})}},
    {"row15_failed_read", "110115FD#0000000000000000",
     ReadParamReply{0x15, 0xFD, 0x0000, false, {0, 0, 0, 0}, std::nullopt}},
    {"row16_set_zero", "0600FD01#0100000000000000", SetZero{0xFD, 0x01}},
    {"row17_active_report_off", "1800FD01#0102030405060000", SetActiveReport{0xFD, 0x01, false}},
    {"row17_active_report_on", "1800FD0C#0102030405060100", SetActiveReport{0xFD, 0x0C, true}},
    {"row19_stop", "0400FD0C#0000000000000000", Stop{0xFD, 0x0C, false}},
    {"row19_clear_fault", "0400FD0C#0100000000000000", Stop{0xFD, 0x0C, true}},
    {"row20_set_can_id", "0701FD7F#0000000000000000", SetCanId{0xFD, 0x7F, 0x01}},
    {"row21_set_protocol_mit", "1900FE0A#0102030405060200", SetProtocol{0xFE, 0x0A, Protocol::mit}},
    // §3 notes: the firmware-version read and its type-2 answer (0.3.1.42).
    {"version_request", "0400FD01#00C4000000000000", FirmwareVersionRequest{0xFD, 0x01}},
    {"version_reply", "028001FD#00C4560003012A00",
     FirmwareVersion{0x01, 0xFD, MotorMode::run, 0, {0x00, 0x03, 0x01, 0x2A}}},
    // §3 table: save, baud rate; §7: a fault report (over-temperature + stall, warning set).
    {"save", "1600FD01#0102030405060708", Save{0xFD, 0x01}},
    {"set_baud_500k", "1700FD01#0102030405060200", SetBaudRate{0xFD, 0x01, BaudRate::b500k}},
    {"fault_report", "150001FD#0140000001000000",
     FaultReport{0x01, 0xFD, fault_word::over_temperature | fault_word::stall_overload,
                 warning_word::over_temperature}},
};

INSTANTIATE_TEST_SUITE_P(Spec, ExactWorkedFrame, ::testing::ValuesIn(kExactRows),
                         [](const auto& info) { return info.param.name; });

// Byte 7 of types 23, 24 and 25 is free: the maker's sample program sends 0x08 there. Such a
// frame is the same request, in either decode, and bytewrist's own encoding sends 00.
const ExactRow kFreeByte7Rows[] = {
    {"report_on_byte7_08", "1800FD01#0102030405060108", SetActiveReport{0xFD, 0x01, true}},
    {"report_off_byte7_ff", "1800FD01#01020304050600FF", SetActiveReport{0xFD, 0x01, false}},
    {"baud_500k_byte7_08", "1700FD01#0102030405060208", SetBaudRate{0xFD, 0x01, BaudRate::b500k}},
    {"protocol_mit_byte7_08", "1900FD01#0102030405060208", SetProtocol{0xFD, 0x01, Protocol::mit}},
};

class FreeByte7Frame : public ::testing::TestWithParam<ExactRow> {};

TEST_P(FreeByte7Frame, DecodesAsTheRequestFromTheHost) {
  const auto decoded = decode(frame(GetParam().text), rs03());
  ASSERT_TRUE(decoded.has_value()) << decoded.error().message();
  EXPECT_TRUE(*decoded == GetParam().message) << message_name(*decoded);
  const auto addressed = decode_request(frame(GetParam().text), 0x01, rs03());
  ASSERT_TRUE(addressed.has_value()) << addressed.error().message();
  EXPECT_TRUE(*addressed == GetParam().message);
}

TEST_P(FreeByte7Frame, ReencodesWithByte7Zero) {
  CanFrame expected = frame(GetParam().text);
  expected.data[7] = 0;
  const auto encoded = encode(*decode(frame(GetParam().text), rs03()), rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_EQ(encoded->frame, expected);
}

INSTANTIATE_TEST_SUITE_P(Sample, FreeByte7Frame, ::testing::ValuesIn(kFreeByte7Rows),
                         [](const auto& info) { return info.param.name; });

TEST(WorkedFrame, ReportOnWithByte7IsNoFeedbackFromMotor253) {
  const auto decoded = decode_feedback(frame("1800FD01#0102030405060108"), rs03());
  ASSERT_FALSE(decoded.has_value());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::unexpected_type);
}

TEST(WorkedFrame, Row14MechPosReplyHoldsMinus4p26eMinus5Rad) {
  const auto decoded = decode(frame("110001FD#19700000ABAA32B8"), rs03());
  ASSERT_TRUE(decoded.has_value());
  const auto& reply = std::get<ReadParamReply>(*decoded);
  ASSERT_TRUE(reply.value.has_value());
  EXPECT_NEAR(std::get<float>(*reply.value), -4.26e-5f, 0.005e-5f);
}

// ---- status frames (types 2 and 24): the physical values of §9 -------------------------------

struct StatusRow {
  std::string name;
  std::string text;
  bool active_report;
  MotorMode mode;
  double position, velocity, torque, temperature;
  double tolerance;  // half a unit of the last digit §9 states
};

void PrintTo(const StatusRow& row, std::ostream* os) {
  *os << row.name << " " << row.text;
}

class StatusWorkedFrame : public ::testing::TestWithParam<StatusRow> {};

TEST_P(StatusWorkedFrame, DecodesToTheSpecValues) {
  const StatusRow& row = GetParam();
  const auto decoded = decode_feedback(frame(row.text), rs03());
  ASSERT_TRUE(decoded.has_value()) << decoded.error().message();
  EXPECT_EQ(decoded->motor, 0x01);
  EXPECT_EQ(decoded->host, 0xFD);
  EXPECT_EQ(decoded->active_report, row.active_report);
  EXPECT_EQ(decoded->mode, row.mode);
  EXPECT_EQ(decoded->faults, 0);
  EXPECT_NEAR(decoded->position, row.position, row.tolerance);
  EXPECT_NEAR(decoded->velocity, row.velocity, row.tolerance);
  EXPECT_NEAR(decoded->torque, row.torque, row.tolerance);
  EXPECT_DOUBLE_EQ(decoded->temperature, row.temperature);
}

TEST_P(StatusWorkedFrame, ReencodesItsDecodedValuesToTheSameBytes) {
  const auto decoded = decode_feedback(frame(GetParam().text), rs03());
  ASSERT_TRUE(decoded.has_value());
  const auto encoded = encode_feedback(*decoded, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_EQ(encoded->frame, frame(GetParam().text));
  EXPECT_FALSE(encoded->clamped);
}

// Values: those of §9 where it states them (rows 5, 8), else the manual formula to 4 decimals.
const StatusRow kStatusRows[] = {
    {"row05_enable_reply_run", "028001FD#7FFF7FDA803100F0", false, MotorMode::run, -0.0002, -0.023,
     0.091, 24.0, 0.0005},
    {"row08_moving", "028001FD#7E2875107D9900E6", false, MotorMode::run, -0.1809, -1.709, -1.125,
     23.0, 0.0005},
    {"row09_reset_mode", "020001FD#7FFE7F367FFF00F0", false, MotorMode::reset, -0.0006, -0.1230,
     -0.0009, 24.0, 0.00005},
    {"row12_write_reply", "028001FD#7FFF806D802700F0", false, MotorMode::run, -0.0002, 0.0668,
     0.0723, 24.0, 0.00005},
    {"row16_set_zero_reply", "028001FD#7FFF80537F9200E6", false, MotorMode::run, -0.0002, 0.0510,
     -0.2005, 23.0, 0.00005},
    {"row18_active_report_reset", "180001FD#7FFF80747FFF00F0", true, MotorMode::reset, -0.0002,
     0.0711, -0.0009, 24.0, 0.00005},
};

INSTANTIATE_TEST_SUITE_P(Spec, StatusWorkedFrame, ::testing::ValuesIn(kStatusRows),
                         [](const auto& info) { return info.param.name; });

TEST(WorkedFrame, Row05DecodesToTheSpecsManualFormulaCheck) {
  const auto f = decode_feedback(frame("028001FD#7FFF7FDA803100F0"), rs03());
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->position, -0.00019, 0.000005);
  EXPECT_NEAR(f->velocity, -0.0229, 0.00005);
  EXPECT_NEAR(f->torque, 0.0906, 0.00005);
}

// ---- operation control (type 1) -----------------------------------------------------------------

TEST(WorkedFrame, Row06NeutralOperationControlEncodesTo7FFF) {
  const auto encoded = encode_operation_control(0x01, OperationCommand{}, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_EQ(encoded->frame, frame("017FFF01#7FFF7FFF00000000"));
  EXPECT_FALSE(encoded->clamped);
}

TEST(WorkedFrame, Row06NeutralOperationControlDecodesToZeroWithinOneStep) {
  const auto decoded = decode(frame("017FFF01#7FFF7FFF00000000"), rs03());
  ASSERT_TRUE(decoded.has_value());
  const auto& control = std::get<OperationControl>(*decoded);
  EXPECT_EQ(control.motor, 0x01);
  EXPECT_NEAR(control.command.position, 0.0, 2 * 12.57 / 65535);
  EXPECT_NEAR(control.command.velocity, 0.0, 2 * 20.0 / 65535);
  EXPECT_NEAR(control.command.torque, 0.0, 2 * 60.0 / 65535);
  EXPECT_EQ(control.command.kp, 0.0);
  EXPECT_EQ(control.command.kd, 0.0);
}

TEST(WorkedFrame, Row07OperationControlEncodesToTheManualFormulaBytes) {
  const OperationCommand command{1.0, 0.5, 50.0, 2.0, 5.0};
  const auto encoded = encode_operation_control(0x01, command, rs03());
  ASSERT_TRUE(encoded.has_value());
  EXPECT_EQ(encoded->frame, frame("018AAA01#8A2E8332028F051E"));
}

TEST(WorkedFrame, Row07OperationControlDecodesToItsCommandWithinOneStep) {
  const auto decoded = decode(frame("018AAA01#8A2E8332028F051E"), rs03());
  ASSERT_TRUE(decoded.has_value());
  const auto& c = std::get<OperationControl>(*decoded).command;
  EXPECT_NEAR(c.position, 1.0, 2 * 12.57 / 65535);
  EXPECT_NEAR(c.velocity, 0.5, 2 * 20.0 / 65535);
  EXPECT_NEAR(c.kp, 50.0, 5000.0 / 65535);
  EXPECT_NEAR(c.kd, 2.0, 100.0 / 65535);
  EXPECT_NEAR(c.torque, 5.0, 2 * 60.0 / 65535);
}

// ---- other protocols ----------------------------------------------------------------------------

TEST(WorkedFrame, Row22MitProtocolFramesAreStandardFramesNotPrivateProtocol) {
  for (const char* text : {"07F#FFFFFFFFFFFFFFFC", "17F#0000A0400000A040"}) {
    const auto decoded = decode(frame(text), rs03());
    ASSERT_FALSE(decoded.has_value()) << text;
    EXPECT_EQ(decoded.error().kind, DecodeErrorKind::standard_frame) << text;
  }
}

}  // namespace
}  // namespace bytewrist::robstride
