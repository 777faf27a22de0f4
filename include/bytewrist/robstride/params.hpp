// The parameter table of the drives (docs/robstride-protocol.md §6), read and written with
// communication types 17 and 18: index, name, value type, access; typed values and their 4 wire
// bytes (little-endian, IEEE-754 float32 for floats, 1- and 2-byte values from byte 4 on).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <limits>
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

// The table's indices, by the manual's names: code names a parameter, never its number.
namespace param {
inline constexpr std::uint16_t run_mode = 0x7005;
inline constexpr std::uint16_t iq_ref = 0x7006;
inline constexpr std::uint16_t spd_ref = 0x700A;
inline constexpr std::uint16_t limit_torque = 0x700B;
inline constexpr std::uint16_t cur_kp = 0x7010;
inline constexpr std::uint16_t cur_ki = 0x7011;
inline constexpr std::uint16_t cur_filt_gain = 0x7014;
inline constexpr std::uint16_t loc_ref = 0x7016;
inline constexpr std::uint16_t limit_spd = 0x7017;
inline constexpr std::uint16_t limit_cur = 0x7018;
inline constexpr std::uint16_t mechPos = 0x7019;
inline constexpr std::uint16_t iqf = 0x701A;
inline constexpr std::uint16_t mechVel = 0x701B;
inline constexpr std::uint16_t VBUS = 0x701C;
inline constexpr std::uint16_t rotation = 0x701D;
inline constexpr std::uint16_t loc_kp = 0x701E;
inline constexpr std::uint16_t spd_kp = 0x701F;
inline constexpr std::uint16_t spd_ki = 0x7020;
inline constexpr std::uint16_t spd_filt_gain = 0x7021;
inline constexpr std::uint16_t acc_rad = 0x7022;
inline constexpr std::uint16_t vel_max = 0x7024;
inline constexpr std::uint16_t acc_set = 0x7025;
inline constexpr std::uint16_t EPScan_time = 0x7026;
inline constexpr std::uint16_t canTimeout = 0x7028;
inline constexpr std::uint16_t zero_sta = 0x7029;
inline constexpr std::uint16_t damper = 0x702A;
inline constexpr std::uint16_t add_offset = 0x702B;
inline constexpr std::uint16_t alveolous_open = 0x702C;
inline constexpr std::uint16_t iq_test = 0x702D;
inline constexpr std::uint16_t dcc_set = 0x702E;
}  // namespace param

// The host-tool parameters (Motor Studio's 0x20xx/0x30xx space) that public clients read with type
// 17 (the maker's Python SDK: 0x2005, 0x3016, 0x3017, 0x302C); floats, read-only here.
namespace host_param {
inline constexpr std::uint16_t mechOffset = 0x2005;
inline constexpr std::uint16_t mechPos = 0x3016;
inline constexpr std::uint16_t mechVel = 0x3017;
inline constexpr std::uint16_t torque_fdb = 0x302C;
}  // namespace host_param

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
// The host-tool parameters above, by index; names are prefixed "host." ("host.mechPos").
std::span<const ParamInfo> host_tool_parameters();
Expected<ParamInfo, ParamError> find_param(std::string_view name);

std::string_view type_name(ParamType type);  // "uint8", "uint16", "uint32", "int16", "float"
ParamType type_of(const ParamValue& value);

// The wire bytes of a value; unused high bytes are 0.
ParamBytes encode_param_value(const ParamValue& value);
// The value of the given type held by the wire bytes (unused bytes are ignored).
ParamValue decode_param_value(ParamType type, const ParamBytes& bytes);

// A value checked against a parameter: right type, finite, and (for writes) writable.
Status<ParamError> check_param_write(const ParamInfo& param, const ParamValue& value);

// canTimeout counts ticks of 50 µs; 0 switches the drive's communication watchdog off.
inline constexpr std::chrono::microseconds kCanTimeoutTick{50};
// canTimeout ticks for a timeout in seconds, at least 1 (0 would disable the watchdog).
std::uint32_t can_timeout_ticks(double seconds);
// The largest timeout canTimeout can hold (s).
inline constexpr double kMaxCanTimeoutSeconds =
    std::numeric_limits<std::uint32_t>::max() *
    std::chrono::duration<double>(kCanTimeoutTick).count();

}  // namespace bytewrist::robstride
