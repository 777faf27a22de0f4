// The manuals' float <-> unsigned-integer field mapping (docs/robstride-protocol.md §5): clamp,
// then truncate. bits = 16 for the private protocol (the MIT protocol uses 12 for some fields).
#pragma once

#include <cstdint>
#include <string_view>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::robstride {

struct Quantised {
  std::uint16_t code = 0;
  bool clamped = false;  // the value lay outside [min, max] and was clamped onto the limit
};

struct NonFiniteValue {
  std::string_view message() const { return "value is not a finite number"; }
};

// float_to_uint of the manual: x clamped to [min, max], then (x - min)·(2^bits - 1)/(max - min)
// truncated (robust to floating-point rounding: float_to_uint(uint_to_float(u)) == u). A NaN or an
// infinity is an error, never a code. Requires min < max, 1 <= bits <= 16.
Expected<Quantised, NonFiniteValue> float_to_uint(double x, double min, double max, int bits = 16);

// uint_to_float of the manual: u·(max - min)/(2^bits - 1) + min.
double uint_to_float(std::uint16_t u, double min, double max, int bits = 16);

}  // namespace bytewrist::robstride
