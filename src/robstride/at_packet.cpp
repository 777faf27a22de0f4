#include "bytewrist/robstride/at_packet.hpp"

#include <algorithm>
#include <cstring>

namespace bytewrist::robstride::at {
namespace {

constexpr std::uint32_t kExtendedFlag = 0x4;
constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;
constexpr std::uint32_t kMaxStandardId = 0x7FF;

std::uint32_t id_word(const CanFrame& frame) {
  return frame.extended ? (frame.id << 3) | kExtendedFlag : frame.id << 21;
}

// The frame an ID word means, or empty when the word has bits no data frame sets (bit 1 is the
// remote-frame flag, bit 0 reserved; a standard ID leaves bits 20..3 clear).
std::optional<CanFrame> frame_of(std::uint32_t word) {
  CanFrame frame;
  frame.extended = (word & kExtendedFlag) != 0;
  frame.id = frame.extended ? word >> 3 : word >> 21;
  if (id_word(frame) != word) return std::nullopt;
  return frame;
}

bool is_lead(const std::uint8_t* p) {
  return p[0] == 'A' && p[1] == 'T';
}

}  // namespace

std::size_t encode(const CanFrame& frame, std::span<std::uint8_t, kMaxPacket> out) {
  if (frame.len > 8 || frame.id > (frame.extended ? kMaxExtendedId : kMaxStandardId)) return 0;
  const std::uint32_t word = id_word(frame);
  out[0] = 'A';
  out[1] = 'T';
  out[2] = static_cast<std::uint8_t>(word >> 24);
  out[3] = static_cast<std::uint8_t>(word >> 16);
  out[4] = static_cast<std::uint8_t>(word >> 8);
  out[5] = static_cast<std::uint8_t>(word);
  out[6] = frame.len;
  std::copy_n(frame.data.begin(), frame.len, out.begin() + 7);
  out[7 + frame.len] = '\r';
  out[8 + frame.len] = '\n';
  return packet_size(frame.len);
}

std::optional<CanFrame> decode(std::span<const std::uint8_t> packet) {
  if (packet.size() < kOverhead || !is_lead(packet.data())) return std::nullopt;
  const std::uint8_t len = packet[6];
  if (len > 8 || packet.size() != packet_size(len)) return std::nullopt;
  if (packet[7 + len] != '\r' || packet[8 + len] != '\n') return std::nullopt;
  const std::uint32_t word = (std::uint32_t{packet[2]} << 24) | (std::uint32_t{packet[3]} << 16) |
                             (std::uint32_t{packet[4]} << 8) | std::uint32_t{packet[5]};
  auto frame = frame_of(word);
  if (!frame) return std::nullopt;
  frame->len = len;
  std::copy_n(packet.begin() + 7, len, frame->data.begin());
  return frame;
}

void PacketParser::compact() {
  if (begin_ == 0) return;
  std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

std::span<std::uint8_t> PacketParser::space() {
  compact();
  return {buffer_.data() + end_, kBuffer - end_};
}

void PacketParser::commit(std::size_t n) {
  end_ += std::min(n, kBuffer - end_);
}

std::size_t PacketParser::feed(std::span<const std::uint8_t> bytes) {
  const std::span<std::uint8_t> room = space();
  const std::size_t n = std::min(room.size(), bytes.size());
  std::copy_n(bytes.begin(), n, room.begin());
  commit(n);
  return n;
}

std::optional<CanFrame> PacketParser::next() {
  while (end_ - begin_ >= 2) {
    const std::uint8_t* p = buffer_.data() + begin_;
    const std::size_t have = end_ - begin_;
    if (!is_lead(p)) {
      ++begin_;
      ++skipped_;
      continue;
    }
    if (have < 7) return std::nullopt;  // the DLC has not come yet
    const std::uint8_t len = p[6];
    if (len <= 8 && have < packet_size(len)) return std::nullopt;  // the rest has not come yet
    if (len > 8 || p[7 + len] != '\r' || p[8 + len] != '\n') {
      ++begin_;  // not a packet here: search on one byte later
      ++skipped_;
      continue;
    }
    auto frame = decode({p, packet_size(len)});
    begin_ += packet_size(len);
    if (frame) return frame;
    ++rejected_;
  }
  // A lone last byte can only matter if it is the 'A' of a lead still to come.
  if (end_ - begin_ == 1 && buffer_[begin_] != 'A') {
    ++begin_;
    ++skipped_;
  }
  return std::nullopt;
}

}  // namespace bytewrist::robstride::at
