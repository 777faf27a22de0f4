// The maker's USB-CAN module's AT packets: the manual's worked example, every worked frame of the
// protocol through the packet form, and the parser's resynchronisation on garbage.
#include "bytewrist/robstride/at_packet.hpp"

#include <gtest/gtest.h>

#include <string>
#include <variant>
#include <vector>

#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride::at {
namespace {

using test::frame;
using Bytes = std::vector<std::uint8_t>;

// The RS02 manual's example: write run_mode = 1 to motor 1 from host 0xFD.
const Bytes kWorkedExample = {0x41, 0x54, 0x90, 0x07, 0xe8, 0x0c, 0x08, 0x05, 0x70,
                              0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x0d, 0x0a};

Bytes packet_of(const CanFrame& f) {
  Packet out{};
  const std::size_t n = encode(f, out);
  return Bytes(out.begin(), out.begin() + n);
}

std::vector<CanFrame> parse_all(PacketParser& parser, const Bytes& bytes) {
  EXPECT_EQ(parser.feed(bytes), bytes.size());
  std::vector<CanFrame> frames;
  while (auto f = parser.next()) frames.push_back(*f);
  return frames;
}

TEST(AtPacket, WorkedExampleIsTypeEighteenHostFdMotorOneWritingRunModeOne) {
  const auto decoded = decode(kWorkedExample);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, frame("1200FD01#0570000001000000"));
  const auto message = robstride::decode(*decoded, test::rs03());
  ASSERT_TRUE(message.has_value()) << message.error().message();
  const auto* write = std::get_if<WriteParam>(&*message);
  ASSERT_NE(write, nullptr) << message_name(*message);
  EXPECT_EQ(write->host, 0xFD);
  EXPECT_EQ(write->motor, 0x01);
  EXPECT_EQ(write->index, 0x7005);  // run_mode
  ASSERT_TRUE(write->value.has_value());
  EXPECT_EQ(std::get<std::uint8_t>(*write->value), 1);
}

TEST(AtPacket, WorkedExampleEncodesToTheManualsBytes) {
  EXPECT_EQ(packet_of(frame("1200FD01#0570000001000000")), kWorkedExample);
}

// Every frame of the protocol's worked examples (docs/robstride-protocol.md), and frames of every
// length and both ID formats.
class WorkedFrameThroughPacket : public ::testing::TestWithParam<std::string> {};

TEST_P(WorkedFrameThroughPacket, RoundTripsExactly) {
  const CanFrame original = frame(GetParam());
  const Bytes packet = packet_of(original);
  ASSERT_EQ(packet.size(), packet_size(original.len));
  EXPECT_EQ(decode(packet), original);
  PacketParser parser;
  EXPECT_EQ(parse_all(parser, packet), std::vector<CanFrame>{original});
}

INSTANTIATE_TEST_SUITE_P(
    ProtocolFrames, WorkedFrameThroughPacket,
    ::testing::Values(
        "000001FE#457B30020C323817", "0000FD01#0000000000000000", "017FFF01#7FFF7FFF00000000",
        "018AAA01#8A2E8332028F051E", "020001FD#7FFE7F367FFF00F0", "028001FD#00C4560003012A00",
        "028001FD#7E2875107D9900E6", "028001FD#7FFF7FDA803100F0", "028001FD#7FFF80537F9200E6",
        "028001FD#7FFF806D802700F0", "0300FD01#0000000000000000", "0300FD7F#0000000000000000",
        "0400FD01#00C4000000000000", "0400FD0C#0000000000000000", "0400FD0C#0100000000000000",
        "0600FD01#0100000000000000", "0701FD7F#0000000000000000", "110001FD#19700000ABAA32B8",
        "11007FFD#1E7000000000F041", "1100FD01#1970000000000000", "1100FD7F#1E70000000000000",
        "110115FD#0000000000000000", "1200AA7F#0570000001000000", "1200FD01#0570000001000000",
        "1200FD01#0A70000000000000", "150001FD#0140000001000000", "1600FD01#0102030405060708",
        "1700FD01#0102030405060200", "1700FD01#0102030405060208", "180001FD#7FFF80747FFF00F0",
        "1800FD01#0102030405060000", "1800FD01#01020304050600FF", "1800FD01#0102030405060108",
        "1800FD0C#0102030405060100", "1900FD01#0102030405060208", "1900FE0A#0102030405060200",
        "1FFFFFFF#", "00000000#AA", "001#0102030405", "7FF#FFFFFFFFFFFFFFFF", "000#"));

TEST(AtPacket, IdIsShiftedLeftByThreeWithTheExtendedFlag) {
  const Bytes packet = packet_of(frame("00000001#"));
  EXPECT_EQ(packet, (Bytes{'A', 'T', 0x00, 0x00, 0x00, 0x0C, 0x00, '\r', '\n'}));
}

TEST(AtPacket, FramesNoPacketCanCarryEncodeToNothing) {
  Packet out{};
  CanFrame too_long = frame("1200FD01#0570000001000000");
  too_long.len = 9;
  EXPECT_EQ(encode(too_long, out), 0u);
  CanFrame wide_id = frame("1200FD01#");
  wide_id.id = 0x20000000;
  EXPECT_EQ(encode(wide_id, out), 0u);
  CanFrame wide_standard = frame("001#");
  wide_standard.id = 0x800;
  EXPECT_EQ(encode(wide_standard, out), 0u);
}

TEST(AtPacket, DecodeRefusesAnythingButOneWellFormedPacket) {
  Bytes bad_trailer = kWorkedExample;
  bad_trailer[16] = 0x0B;
  EXPECT_FALSE(decode(bad_trailer));
  Bytes bad_lead = kWorkedExample;
  bad_lead[1] = 'X';
  EXPECT_FALSE(decode(bad_lead));
  Bytes short_packet(kWorkedExample.begin(), kWorkedExample.end() - 1);
  EXPECT_FALSE(decode(short_packet));
  Bytes remote = kWorkedExample;
  remote[5] |= 0x2;  // the remote-frame flag: not a data frame
  EXPECT_FALSE(decode(remote));
}

TEST(AtPacketParser, DropsGarbageBeforeAPacket) {
  PacketParser parser;
  Bytes stream = {0x00, 'A', 0xFF, 'T', 'A', 0x13, 0x0d, 0x0a};
  stream.insert(stream.end(), kWorkedExample.begin(), kWorkedExample.end());
  EXPECT_EQ(parse_all(parser, stream), std::vector<CanFrame>{*decode(kWorkedExample)});
  EXPECT_EQ(parser.skipped_bytes(), 8u);
}

TEST(AtPacketParser, ALeadWithADlcAboveEightIsNotAPacketAndTheSearchGoesOnOneByteLater) {
  PacketParser parser;
  Bytes real = {'A', 'T', 0x00, 0x00, 0x00, 0x0C, 0x00, '\r', '\n'};
  Bytes bytes = {'A', 'T', 0x01, 0x02, 0x03, 0x04, 0x09};  // DLC 9
  bytes.insert(bytes.end(), real.begin(), real.end());
  EXPECT_EQ(parse_all(parser, bytes), std::vector<CanFrame>{frame("00000001#")});
}

TEST(AtPacketParser, APacketInsideABrokenOneIsFound) {
  // A lead whose DLC promises 8 bytes, cut short by a whole packet: no "\r\n" at its place.
  PacketParser parser;
  Bytes stream = {'A', 'T', 0x90, 0x07, 0xe8, 0x0c, 0x08, 0x05};
  stream.insert(stream.end(), kWorkedExample.begin(), kWorkedExample.end());
  EXPECT_EQ(parse_all(parser, stream), std::vector<CanFrame>{*decode(kWorkedExample)});
  EXPECT_EQ(parser.skipped_bytes(), 8u);
}

TEST(AtPacketParser, KeepsAPartialPacketUntilItsRestComes) {
  PacketParser parser;
  for (std::size_t split = 1; split < kWorkedExample.size(); ++split) {
    const Bytes head(kWorkedExample.begin(), kWorkedExample.begin() + split);
    const Bytes rest(kWorkedExample.begin() + split, kWorkedExample.end());
    EXPECT_TRUE(parse_all(parser, head).empty()) << "split at " << split;
    EXPECT_EQ(parse_all(parser, rest), std::vector<CanFrame>{*decode(kWorkedExample)})
        << "split at " << split;
  }
  EXPECT_EQ(parser.skipped_bytes(), 0u);
}

TEST(AtPacketParser, ARemoteFramePacketIsConsumedNotYielded) {
  PacketParser parser;
  Bytes remote = kWorkedExample;
  remote[5] |= 0x2;
  Bytes stream = remote;
  stream.insert(stream.end(), kWorkedExample.begin(), kWorkedExample.end());
  EXPECT_EQ(parse_all(parser, stream), std::vector<CanFrame>{*decode(kWorkedExample)});
  EXPECT_EQ(parser.rejected_packets(), 1u);
  EXPECT_EQ(parser.skipped_bytes(), 0u);
}

TEST(AtPacketParser, ANonStopStreamOfGarbageNeverFillsTheBuffer) {
  PacketParser parser;
  const Bytes garbage(PacketParser::kBuffer - kMaxPacket, 'A');
  for (int round = 0; round < 3; ++round) {
    EXPECT_TRUE(parse_all(parser, garbage).empty());
    EXPECT_GE(parser.space().size(), PacketParser::kBuffer - kMaxPacket);
  }
  EXPECT_EQ(parse_all(parser, kWorkedExample), std::vector<CanFrame>{*decode(kWorkedExample)});
}

TEST(AtPacketRate, ThreeMotorsRoundTripThroughTheSerialLineAndTheUsbDelivery) {
  EXPECT_NEAR(serial_seconds(8, 921600), 170.0 / 921600, 1e-12);
  EXPECT_NEAR(max_cycle_rate_hz(921600, 3), 1.0 / (6 * 170.0 / 921600 + 0.002), 1e-9);
  EXPECT_GT(max_cycle_rate_hz(921600, 3), 250.0);
  EXPECT_LT(max_cycle_rate_hz(921600, 3), 333.0);
  EXPECT_LT(max_cycle_rate_hz(115200, 3), 100.0);
}

}  // namespace
}  // namespace bytewrist::robstride::at
