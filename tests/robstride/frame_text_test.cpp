#include <gtest/gtest.h>

#include "bytewrist/robstride/frame_text.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

CanFrame extended(std::uint32_t id, std::array<std::uint8_t, 8> data, std::uint8_t len = 8) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.data = data;
  return f;
}

TEST(FrameText, ParsesAnExtendedCansendFrame) {
  const auto f = parse_cansend("028001FD#7E2875107D9900E6");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(*f, extended(0x028001FD, {0x7E, 0x28, 0x75, 0x10, 0x7D, 0x99, 0x00, 0xE6}));
}

TEST(FrameText, ParsesAStandardCansendFrameFromThreeDigits) {
  const auto f = parse_cansend("17F#0000A0400000A040");
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->extended);
  EXPECT_EQ(f->id, 0x17Fu);
}

TEST(FrameText, AcceptsDotsBetweenBytesAndLowerCase) {
  EXPECT_EQ(*parse_cansend("0300fd01#00.00.00.00.00.00.00.00"),
            extended(0x0300FD01, {0, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(FrameText, KeepsTheLengthOfAShortFrame) {
  const auto f = parse_cansend("0300FD01#0102");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->len, 2);
}

TEST(FrameText, RejectsIdentifiersOfTheWrongWidthOrRange) {
  EXPECT_EQ(parse_cansend("300FD01#00").error().kind, FrameTextErrorKind::bad_identifier);
  EXPECT_EQ(parse_cansend("800#00").error().kind, FrameTextErrorKind::bad_identifier);
  EXPECT_EQ(parse_cansend("2300FD01#00").error().kind, FrameTextErrorKind::bad_identifier);
  EXPECT_EQ(parse_cansend("0300FG01#00").error().kind, FrameTextErrorKind::bad_identifier);
}

TEST(FrameText, RejectsBadData) {
  EXPECT_EQ(parse_cansend("0300FD01#0").error().kind, FrameTextErrorKind::bad_data);
  EXPECT_EQ(parse_cansend("0300FD01#zz").error().kind, FrameTextErrorKind::bad_data);
  EXPECT_EQ(parse_cansend("0300FD01#000000000000000000").error().kind,
            FrameTextErrorKind::bad_data);
}

TEST(FrameText, RejectsARemoteFrame) {
  EXPECT_EQ(parse_cansend("0300FD01#R").error().kind, FrameTextErrorKind::remote_frame);
}

TEST(FrameText, RejectsTextWithoutAHash) {
  EXPECT_EQ(parse_cansend("hello").error().kind, FrameTextErrorKind::not_a_frame);
  EXPECT_EQ(parse_cansend("   ").error().kind, FrameTextErrorKind::empty);
}

TEST(FrameText, ParsesACandumpLogLine) {
  const auto f = parse_candump_line("(1700000000.123456) vcan0 0300FD01#0000000000000000\n");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(*f, extended(0x0300FD01, {}));
}

TEST(FrameText, ParsesADefaultCandumpLine) {
  const auto f = parse_candump_line("  vcan0  028001FD   [8]  7E 28 75 10 7D 99 00 E6");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(*f, extended(0x028001FD, {0x7E, 0x28, 0x75, 0x10, 0x7D, 0x99, 0x00, 0xE6}));
}

TEST(FrameText, ParsesADefaultCandumpLineWithATimestampAndAsciiColumn) {
  const auto f = parse_candump_line(
      " (1700000000.123456)  vcan0  0300FD01   [8]  41 42 00 00 00 00 00 00   'AB......'");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->id, 0x0300FD01u);
  EXPECT_EQ(f->data[0], 0x41);
}

TEST(FrameText, ParsesAShortDefaultCandumpLineAndAStandardOne) {
  const auto f = parse_candump_line("  vcan0  07F   [2]  FF FC");
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->extended);
  EXPECT_EQ(f->len, 2);
}

TEST(FrameText, RejectsACandumpLineWhoseLengthDoesNotMatchItsBytes) {
  EXPECT_EQ(parse_candump_line("  vcan0  0300FD01   [8]  00 00").error().kind,
            FrameTextErrorKind::bad_length);
  EXPECT_EQ(parse_candump_line("  vcan0  0300FD01   [9]  00").error().kind,
            FrameTextErrorKind::bad_length);
}

TEST(FrameText, RejectsACandumpRemoteRequestLine) {
  EXPECT_EQ(parse_candump_line("  vcan0  123   [0]  remote request").error().kind,
            FrameTextErrorKind::remote_frame);
}

TEST(FrameText, RejectsALineInNoKnownFormat) {
  EXPECT_EQ(parse_candump_line("interface vcan0 is down").error().kind,
            FrameTextErrorKind::not_a_frame);
  EXPECT_EQ(parse_candump_line("").error().kind, FrameTextErrorKind::empty);
}

TEST(FrameText, FormatsFramesAsCansendText) {
  EXPECT_EQ(
      format_cansend(extended(0x028001FD, {0x7E, 0x28, 0x75, 0x10, 0x7D, 0x99, 0x00, 0xE6})).view(),
      "028001FD#7E2875107D9900E6");
  CanFrame standard = extended(0x7F, {0xFF, 0xFC}, 2);
  standard.extended = false;
  EXPECT_EQ(format_cansend(standard).view(), "07F#FFFC");
}

TEST(FrameText, FormatsWhatItParses) {
  for (const char* text : {"0000FD01#0000000000000000", "17F#0000A0400000A040", "0300FD01#"}) {
    EXPECT_EQ(format_cansend(*parse_cansend(text)).view(), text);
  }
}

}  // namespace
}  // namespace bytewrist::robstride
