#include "bytewrist/robstride/params.hpp"

#include <array>
#include <bit>
#include <cmath>

namespace bytewrist::robstride {

namespace {

using enum ParamType;
constexpr ParamAccess RW = ParamAccess::read_write;
constexpr ParamAccess R = ParamAccess::read_only;

// spec/robstride-protocol.md §6, ordered by index.
constexpr auto kTable = std::to_array<ParamInfo>({
    {0x7005, "run_mode", uint8, RW},        {0x7006, "iq_ref", float32, RW},
    {0x700A, "spd_ref", float32, RW},       {0x700B, "limit_torque", float32, RW},
    {0x7010, "cur_kp", float32, RW},        {0x7011, "cur_ki", float32, RW},
    {0x7014, "cur_filt_gain", float32, RW}, {0x7016, "loc_ref", float32, RW},
    {0x7017, "limit_spd", float32, RW},     {0x7018, "limit_cur", float32, RW},
    {0x7019, "mechPos", float32, R},        {0x701A, "iqf", float32, R},
    {0x701B, "mechVel", float32, R},        {0x701C, "VBUS", float32, R},
    {0x701D, "rotation", int16, RW},        {0x701E, "loc_kp", float32, RW},
    {0x701F, "spd_kp", float32, RW},        {0x7020, "spd_ki", float32, RW},
    {0x7021, "spd_filt_gain", float32, RW}, {0x7022, "acc_rad", float32, RW},
    {0x7024, "vel_max", float32, RW},       {0x7025, "acc_set", float32, RW},
    {0x7026, "EPScan_time", uint16, RW},    {0x7028, "canTimeout", uint32, RW},
    {0x7029, "zero_sta", uint8, RW},        {0x702A, "damper", uint8, RW},
    {0x702B, "add_offset", float32, RW},    {0x702C, "alveolous_open", uint8, RW},
    {0x702D, "iq_test", uint8, RW},         {0x702E, "dcc_set", float32, RW},
});

std::uint32_t load_le(const ParamBytes& b) {
  return std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
         std::uint32_t{b[3]} << 24;
}

ParamBytes store_le(std::uint32_t v) {
  return {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
          static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
}

}  // namespace

std::string_view ParamError::message() const {
  switch (kind) {
    case ParamErrorKind::unknown_index:
      return "unknown parameter index";
    case ParamErrorKind::unknown_name:
      return "unknown parameter name";
    case ParamErrorKind::type_mismatch:
      return "value type does not match the parameter's type";
    case ParamErrorKind::not_finite:
      return "parameter value is not a finite number";
    case ParamErrorKind::read_only:
      return "parameter is read-only";
  }
  return "parameter error";
}

std::span<const ParamInfo> parameter_table() {
  return kTable;
}

Expected<ParamInfo, ParamError> find_param(std::uint16_t index) {
  for (const ParamInfo& p : parameter_table()) {
    if (p.index == index) return p;
  }
  return unexpected(ParamError{ParamErrorKind::unknown_index});
}

Expected<ParamInfo, ParamError> find_param(std::string_view name) {
  for (const ParamInfo& p : parameter_table()) {
    if (p.name == name) return p;
  }
  return unexpected(ParamError{ParamErrorKind::unknown_name});
}

std::string_view type_name(ParamType type) {
  switch (type) {
    case uint8:
      return "uint8";
    case uint16:
      return "uint16";
    case uint32:
      return "uint32";
    case int16:
      return "int16";
    case float32:
      return "float";
  }
  return "?";
}

ParamType type_of(const ParamValue& value) {
  return static_cast<ParamType>(value.index());
}

ParamBytes encode_param_value(const ParamValue& value) {
  return std::visit(
      [](auto v) -> ParamBytes {
        using T = decltype(v);
        if constexpr (std::is_same_v<T, float>) {
          return store_le(std::bit_cast<std::uint32_t>(v));
        } else if constexpr (std::is_same_v<T, std::int16_t>) {
          return store_le(std::bit_cast<std::uint16_t>(v));
        } else {
          return store_le(v);
        }
      },
      value);
}

ParamValue decode_param_value(ParamType type, const ParamBytes& bytes) {
  const std::uint32_t word = load_le(bytes);
  switch (type) {
    case uint8:
      return static_cast<std::uint8_t>(word);
    case uint16:
      return static_cast<std::uint16_t>(word);
    case uint32:
      return word;
    case int16:
      return std::bit_cast<std::int16_t>(static_cast<std::uint16_t>(word));
    case float32:
      return std::bit_cast<float>(word);
  }
  return word;
}

Status<ParamError> check_param_write(const ParamInfo& param, const ParamValue& value) {
  if (type_of(value) != param.type) return unexpected(ParamError{ParamErrorKind::type_mismatch});
  if (const float* f = std::get_if<float>(&value); f && !std::isfinite(*f)) {
    return unexpected(ParamError{ParamErrorKind::not_finite});
  }
  if (param.access == ParamAccess::read_only) {
    return unexpected(ParamError{ParamErrorKind::read_only});
  }
  return Ok{};
}

}  // namespace bytewrist::robstride
