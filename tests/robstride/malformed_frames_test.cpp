// Decoding never trusts the frame: each way a frame can be wrong has its own typed error.
#include <gtest/gtest.h>

#include <string>

#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

using test::frame;
using test::rs03;

struct BadRow {
  std::string name;
  std::string text;
  DecodeErrorKind kind;
};

void PrintTo(const BadRow& row, std::ostream* os) {
  *os << row.name << " " << row.text;
}

class MalformedFrame : public ::testing::TestWithParam<BadRow> {};

TEST_P(MalformedFrame, IsRejectedWithItsSpecificError) {
  const auto decoded = decode(frame(GetParam().text), rs03());
  ASSERT_FALSE(decoded.has_value());
  EXPECT_EQ(decoded.error().kind, GetParam().kind) << decoded.error().message();
  EXPECT_FALSE(decoded.error().message().empty());
}

using K = DecodeErrorKind;
const BadRow kBadRows[] = {
    {"standard_frame", "07F#FFFFFFFFFFFFFFFC", K::standard_frame},
    {"short_frame", "0300FD01#00000000000000", K::wrong_length},
    {"empty_frame", "0300FD01#", K::wrong_length},
    {"type_5", "0500FD01#0000000000000000", K::unknown_type},
    {"type_19_bulk_read", "1300FD01#0000000000000000", K::unknown_type},
    {"type_31", "1F00FD01#0000000000000000", K::unknown_type},
    {"stop_byte0_2", "0400FD01#0200000000000000", K::malformed_payload},
    {"stop_trailing_bytes", "0400FD01#0000000000000001", K::malformed_payload},
    {"enable_nonzero_data", "0300FD01#0100000000000000", K::malformed_payload},
    {"enable_reserved_id_bits", "0301FD01#0000000000000000", K::malformed_payload},
    {"set_zero_without_01", "0600FD01#0000000000000000", K::malformed_payload},
    {"set_can_id_above_127", "0780FD7F#0000000000000000", K::malformed_payload},
    {"save_wrong_magic", "1600FD01#0102030405060700", K::malformed_payload},
    {"active_report_fcmd_2", "1800FD01#0102030405060200", K::malformed_payload},
    {"baud_rate_fcmd_0", "1700FD01#0102030405060000", K::malformed_payload},
    {"baud_rate_fcmd_5", "1700FD01#0102030405060500", K::malformed_payload},
    {"protocol_fcmd_3", "1900FD01#0102030405060300", K::malformed_payload},
    {"read_request_value_bytes", "1100FD01#1970000000000001", K::malformed_payload},
    {"write_bytes_2_3", "1200FD01#0570010001000000", K::malformed_payload},
    {"read_reply_status_2", "110201FD#1970000000000000", K::malformed_payload},
    {"failed_read_with_payload", "110101FD#1970000000000000", K::malformed_payload},
    {"fault_report_status_bits", "150101FD#0100000000000000", K::malformed_payload},
    {"status_mode_3", "02C001FD#7FFF7FFF7FFF00F0", K::undefined_mode},
    {"report_mode_3", "18C001FD#7FFF7FFF7FFF00F0", K::undefined_mode},
};

INSTANTIATE_TEST_SUITE_P(Cases, MalformedFrame, ::testing::ValuesIn(kBadRows),
                         [](const auto& info) { return info.param.name; });

TEST(Malformed, RejectsAnIdentifierWiderThan29Bits) {
  CanFrame f = frame("0300FD01#0000000000000000");
  f.id |= 0x20000000;
  EXPECT_EQ(decode(f, rs03()).error().kind, DecodeErrorKind::invalid_identifier);
}

TEST(Malformed, RejectsALengthAbove8WithoutReadingPastTheData) {
  CanFrame f = frame("0300FD01#0000000000000000");
  f.len = 15;
  EXPECT_EQ(decode(f, rs03()).error().kind, DecodeErrorKind::wrong_length);
}

TEST(Malformed, RejectsAStatusFrameDecodedAsARequest) {
  const auto decoded = decode(frame("028001FD#7FFF7FDA803100F0"), Direction::host_to_motor, rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::wrong_direction);
}

TEST(Malformed, RejectsARequestDecodedAsAReply) {
  const auto decoded = decode(frame("0300FD01#0000000000000000"), Direction::motor_to_host, rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::wrong_direction);
}

TEST(Malformed, RejectsADeviceIdReplyNotAddressedToFE) {
  const auto decoded = decode(frame("000001FD#457B30020C323817"), Direction::motor_to_host, rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::malformed_payload);
}

TEST(Malformed, RejectsAFirmwareVersionAnswerAsFeedback) {
  const auto decoded = decode_feedback(frame("028001FD#00C4560003012A00"), rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::unexpected_type);
}

TEST(Malformed, RejectsAnActiveReportRequestAsFeedback) {
  const auto decoded = decode_feedback(frame("1800FD01#0102030405060100"), rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::unexpected_type);
}

TEST(Malformed, RejectsAParameterReplyAsFeedback) {
  const auto decoded = decode_feedback(frame("11007FFD#1E7000000000F041"), rs03());
  EXPECT_EQ(decoded.error().kind, DecodeErrorKind::unexpected_type);
}

// Every identifier type and status byte with a few payloads: a value or a typed error, and no
// decoded physical value is ever NaN or outside the model's range.
TEST(Malformed, NeverYieldsANonFiniteOrOutOfRangeValueForAnyTypeAndStatus) {
  const std::uint8_t payloads[][8] = {{0, 0, 0, 0, 0, 0, 0, 0},
                                      {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF},
                                      {1, 2, 3, 4, 5, 6, 1, 0},
                                      {0, 0xC4, 0x56, 1, 2, 3, 4, 5}};
  for (std::uint32_t type = 0; type < 32; ++type) {
    for (std::uint32_t high = 0; high < 256; ++high) {
      for (const auto& payload : payloads) {
        CanFrame f;
        f.id = type << 24 | high << 16 | 0x01FD;
        std::copy(std::begin(payload), std::end(payload), f.data.begin());
        const auto decoded = decode(f, rs03());
        if (!decoded) continue;
        if (const auto* fb = std::get_if<Feedback>(&*decoded)) {
          ASSERT_TRUE(std::abs(fb->position) <= 12.57 && std::abs(fb->velocity) <= 20.0 &&
                      std::abs(fb->torque) <= 60.0 && fb->temperature >= 0.0)
              << format_cansend(f).view();
        }
      }
    }
  }
}

// A frame the decoder accepts is one the encoder would write: decoding loses nothing and invents
// nothing (the version answer's last byte is unspecified and not kept; neither is the free byte 7
// of types 23-25, which bytewrist sends as 00: worked_frames_test.cpp).
TEST(Malformed, ReencodesEveryFrameItAcceptsToTheSameBytes) {
  const std::uint8_t payloads[][8] = {
      {0, 0, 0, 0, 0, 0, 0, 0},       {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF},
      {1, 2, 3, 4, 5, 6, 1, 0},       {1, 0, 0, 0, 0, 0, 0, 0},
      {0x05, 0x70, 0, 0, 1, 0, 0, 0}, {0x19, 0x70, 0, 0, 0xAB, 0xAA, 0x32, 0xB8},
      {1, 2, 3, 4, 5, 6, 7, 8}};
  int accepted = 0;
  for (std::uint32_t type = 0; type < 32; ++type) {
    for (std::uint32_t high = 0; high < 256; ++high) {
      for (std::uint32_t dest : {0x01u, 0xFDu, 0xFEu}) {
        for (const auto& payload : payloads) {
          CanFrame f;
          f.id = type << 24 | high << 16 | (dest == 0x01 ? 0xFD00u : 0x0100u) | dest;
          std::copy(std::begin(payload), std::end(payload), f.data.begin());
          const auto decoded = decode(f, rs03());
          if (!decoded || std::holds_alternative<FirmwareVersion>(*decoded)) continue;
          ++accepted;
          const auto encoded = encode(*decoded, rs03());
          ASSERT_TRUE(encoded.has_value()) << format_cansend(f).view();
          ASSERT_EQ(encoded->frame, f) << message_name(*decoded);
        }
      }
    }
  }
  EXPECT_GT(accepted, 1000);
}

}  // namespace
}  // namespace bytewrist::robstride
