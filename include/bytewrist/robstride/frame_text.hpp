// CAN frames as text, the way can-utils writes them: cansend `ID#DATA` (3 hex digits = standard ID,
// 8 = extended), `candump -L` lines `(1700000000.123456) vcan0 0300FD01#0000000000000000` and
// default candump lines `  vcan0  0300FD01   [8]  00 00 00 00 00 00 00 00`. Pure, no heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/base/expected.hpp"

namespace bytewrist::robstride {

enum class FrameTextErrorKind : std::uint8_t {
  empty,           // nothing but blanks
  bad_identifier,  // not 3 or 8 hex digits, or above the 11/29-bit range
  bad_data,        // odd digit count, non-hex digit, more than 8 bytes
  bad_length,      // candump [N] not 0..8 or not matching the bytes given
  remote_frame,    // an RTR frame (`ID#R`, `remote request`): no data to decode
  not_a_frame,     // a line in none of the formats
};

struct FrameTextError {
  FrameTextErrorKind kind;
  std::string_view message() const;
};

// `ID#DATA`, as cansend takes it (data bytes may be separated by '.').
Expected<CanFrame, FrameTextError> parse_cansend(std::string_view text);

// One candump line, either format.
Expected<CanFrame, FrameTextError> parse_candump_line(std::string_view line);

// `ID#DATA` with upper-case hex: 8 digits for an extended ID, 3 for a standard one. Max 3+1+16.
struct FrameText {
  std::array<char, 32> chars{};
  std::size_t size = 0;
  std::string_view view() const { return {chars.data(), size}; }
};
FrameText format_cansend(const CanFrame& frame);

}  // namespace bytewrist::robstride
