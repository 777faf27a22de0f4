// Byte-level helpers shared by the encoder and the decoder (private to the robstride module).
#pragma once

#include <array>
#include <cstdint>

#include "bytewrist/base/can_frame.hpp"

namespace bytewrist::robstride::detail {

using Data = std::array<std::uint8_t, 8>;

// The payload of types 23, 24 and 25: 01 02 03 04 05 06 F_CMD, then a free byte (sent as 00).
inline constexpr std::array<std::uint8_t, 6> kCommandMagic{1, 2, 3, 4, 5, 6};
// The payload of type 22 (save).
inline constexpr Data kSaveMagic{1, 2, 3, 4, 5, 6, 7, 8};
// Firmware-version read (type 4) and its type-2 answer.
inline constexpr std::uint8_t kVersionByte1 = 0xC4;
inline constexpr std::uint8_t kVersionReplyByte2 = 0x56;

inline void put_be16(Data& d, int at, std::uint16_t v) {
  d[at] = static_cast<std::uint8_t>(v >> 8);
  d[at + 1] = static_cast<std::uint8_t>(v);
}
inline std::uint16_t get_be16(const Data& d, int at) {
  return static_cast<std::uint16_t>(d[at] << 8 | d[at + 1]);
}
inline void put_le16(Data& d, int at, std::uint16_t v) {
  d[at] = static_cast<std::uint8_t>(v);
  d[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
inline std::uint16_t get_le16(const Data& d, int at) {
  return static_cast<std::uint16_t>(d[at] | d[at + 1] << 8);
}
inline void put_le32(Data& d, int at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) d[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_le32(const Data& d, int at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t{d[at + i]} << (8 * i);
  return v;
}

// The status byte of a type-2/24 identifier (bits 23..16): mode in 7..6, faults in 5..0.
inline std::uint8_t status_byte(std::uint8_t mode, std::uint8_t faults) {
  return static_cast<std::uint8_t>((mode & 0x3) << 6 | (faults & 0x3F));
}

inline CanFrame extended_frame(std::uint32_t id, const Data& data = {}) {
  CanFrame f;
  f.id = id;
  f.extended = true;
  f.len = 8;
  f.data = data;
  return f;
}

}  // namespace bytewrist::robstride::detail
