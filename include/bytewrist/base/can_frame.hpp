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

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

}  // namespace bytewrist
