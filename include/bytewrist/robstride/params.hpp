// The parameter table of the drives (spec/robstride-protocol.md §6), read and written with
// communication types 17 and 18: index, name, value type, access; typed values and their 4 wire
// bytes (little-endian, IEEE-754 float32 for floats, 1- and 2-byte values from byte 4 on).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::robstride {

enum class ParamType : std::uint8_t { uint8, uint16, uint32, int16, float32 };
enum class ParamAccess : std::uint8_t { read_only, read_write };

struct ParamInfo {
  std::uint16_t index = 0;
  std::string_view name;
  ParamType type = ParamType::float32;
  ParamAccess access = ParamAccess::read_write;
};

// A parameter value of one of the table's types (the alternative matches ParamType).
using ParamValue = std::variant<std::uint8_t, std::uint16_t, std::uint32_t, std::int16_t, float>;

// Bytes 4..7 of a type 17 reply or type 18 request.
using ParamBytes = std::array<std::uint8_t, 4>;

enum class ParamErrorKind : std::uint8_t {
  unknown_index,
  unknown_name,
  type_mismatch,  // the value's type is not the parameter's
  not_finite,     // a float parameter given NaN or an infinity
  read_only,      // a write to a read-only parameter
};

struct ParamError {
  ParamErrorKind kind;
  std::string_view message() const;
};

// The whole table, ordered by index.
std::span<const ParamInfo> parameter_table();

Expected<ParamInfo, ParamError> find_param(std::uint16_t index);
Expected<ParamInfo, ParamError> find_param(std::string_view name);

std::string_view type_name(ParamType type);  // "uint8", "uint16", "uint32", "int16", "float"
ParamType type_of(const ParamValue& value);

// The wire bytes of a value; unused high bytes are 0.
ParamBytes encode_param_value(const ParamValue& value);
// The value of the given type held by the wire bytes (unused bytes are ignored).
ParamValue decode_param_value(ParamType type, const ParamBytes& bytes);

// A value checked against a parameter: right type, finite, and (for writes) writable.
Status<ParamError> check_param_write(const ParamInfo& param, const ParamValue& value);

}  // namespace bytewrist::robstride
