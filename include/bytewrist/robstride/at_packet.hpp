// The maker's USB-CAN module's serial framing ("AT" packets, docs/adapters.md): one CAN frame is
// 'A' 'T', the 32-bit word (id << 3) | 0x4 big-endian for an extended frame (bxCAN's register
// layout: a standard ID sits in bits 31..21 with bit 2 clear), the DLC, the data, "\r\n". Pure: no
// I/O. The parser takes the bytes of a serial stream as they come and yields the frames in them,
// resynchronising on garbage: bytes before an 'A' 'T' are dropped; a DLC above 8 or no "\r\n" at
// its place means "not a packet here", and the search goes on one byte later.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "bytewrist/base/can_frame.hpp"

namespace bytewrist::robstride::at {

constexpr std::size_t kOverhead = 9;  // 'A' 'T', 4 bytes of ID word, DLC, "\r\n"
constexpr std::size_t kMaxPacket = kOverhead + 8;
constexpr std::size_t packet_size(std::uint8_t len) {
  return kOverhead + len;
}

using Packet = std::array<std::uint8_t, kMaxPacket>;

// The packet of `frame` in out[0, returned size); 0 (nothing written) for a frame no packet can
// carry: a DLC above 8, an extended ID above 29 bits, a standard one above 11.
std::size_t encode(const CanFrame& frame, std::span<std::uint8_t, kMaxPacket> out);
// The frame of exactly one well-formed packet; empty for anything else.
std::optional<CanFrame> decode(std::span<const std::uint8_t> packet);

// Seconds a packet of `len` data bytes occupies a serial line at `baud` (8N1: 10 bit times a byte).
constexpr double serial_seconds(std::uint8_t len, double baud) {
  return static_cast<double>(packet_size(len)) * 10.0 / baud;
}
// The CH340 behind the module delivers to the host in 1 ms USB frames: a reply reaches the host up
// to 2 ms after it crossed the serial line.
constexpr double kUsbDeliverySeconds = 0.002;
// The highest loop rate whose round trip fits a period through the module at `baud`: each cycle's
// `frames` commands out on the serial line, as many replies back on it (a reply follows its
// command), and the USB delivery of the last, at worst; 8-byte frames.
constexpr double max_cycle_rate_hz(double baud, int frames) {
  return 1.0 / (2.0 * frames * serial_seconds(8, baud) + kUsbDeliverySeconds);
}

class PacketParser {
 public:
  static constexpr std::size_t kBuffer = 4096;

  // Appends what room allows of `bytes`; the number taken. Room is always at least
  // kBuffer - kMaxPacket once next() has returned empty.
  std::size_t feed(std::span<const std::uint8_t> bytes);
  // The free space to read into directly, then commit(n) for the n bytes put there.
  std::span<std::uint8_t> space();
  void commit(std::size_t n);

  // The next frame in the bytes so far; empty when none is complete (a partial packet is kept).
  std::optional<CanFrame> next();

  // Bytes dropped as not part of any packet (garbage, a broken packet's start).
  std::uint64_t skipped_bytes() const { return skipped_; }
  // Packets well framed but carrying no data frame this codec accepts (flag bits it does not
  // know, e.g. a remote frame): consumed whole, yielded not.
  std::uint64_t rejected_packets() const { return rejected_; }

 private:
  void compact();

  std::array<std::uint8_t, kBuffer> buffer_{};
  std::size_t begin_ = 0;  // first byte not yet consumed
  std::size_t end_ = 0;    // one past the last byte received
  std::uint64_t skipped_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace bytewrist::robstride::at
