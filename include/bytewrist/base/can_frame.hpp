// A classic CAN data frame as the codec and the transports see it: no I/O, no kernel headers.
#pragma once

#include <array>
#include <cstdint>

namespace bytewrist {

struct CanFrame {
  std::uint32_t id = 0;  // 29-bit (extended) or 11-bit (standard) identifier, without flag bits
  bool extended = true;  // the RobStride private protocol uses extended frames only
  std::uint8_t len = 8;  // data length code, 0..8
  std::array<std::uint8_t, 8> data{};
  // Received only: another program on this computer sent it (SocketCAN marks local loopback),
  // set by a bus told to distrust such frames (CanBus::distrust_local_frames). Not part of the
  // frame: two frames that differ only here are equal.
  bool from_this_host = false;

  friend bool operator==(const CanFrame& a, const CanFrame& b) {
    return a.id == b.id && a.extended == b.extended && a.len == b.len && a.data == b.data;
  }
};

}  // namespace bytewrist
