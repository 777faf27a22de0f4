#include "bytewrist/robstride/params.hpp"

#include <array>
#include <bit>
#include <cmath>

namespace bytewrist::robstride {

namespace {

using enum ParamType;
constexpr ParamAccess RW = ParamAccess::read_write;
constexpr ParamAccess R = ParamAccess::read_only;

// docs/robstride-protocol.md §6, ordered by index.
constexpr auto kTable = std::to_array<ParamInfo>({
    {param::run_mode, "run_mode", uint8, RW},
    {param::iq_ref, "iq_ref", float32, RW},
    {param::spd_ref, "spd_ref", float32, RW},
    {param::limit_torque, "limit_torque", float32, RW},
    {param::cur_kp, "cur_kp", float32, RW},
    {param::cur_ki, "cur_ki", float32, RW},
    {param::cur_filt_gain, "cur_filt_gain", float32, RW},
    {param::loc_ref, "loc_ref", float32, RW},
    {param::limit_spd, "limit_spd", float32, RW},
    {param::limit_cur, "limit_cur", float32, RW},
    {param::mechPos, "mechPos", float32, R},
    {param::iqf, "iqf", float32, R},
    {param::mechVel, "mechVel", float32, R},
    {param::VBUS, "VBUS", float32, R},
    {param::rotation, "rotation", int16, RW},
    {param::loc_kp, "loc_kp", float32, RW},
    {param::spd_kp, "spd_kp", float32, RW},
    {param::spd_ki, "spd_ki", float32, RW},
    {param::spd_filt_gain, "spd_filt_gain", float32, RW},
    {param::acc_rad, "acc_rad", float32, RW},
    {param::vel_max, "vel_max", float32, RW},
    {param::acc_set, "acc_set", float32, RW},
    {param::EPScan_time, "EPScan_time", uint16, RW},
    {param::canTimeout, "canTimeout", uint32, RW},
    {param::zero_sta, "zero_sta", uint8, RW},
    {param::damper, "damper", uint8, RW},
    {param::add_offset, "add_offset", float32, RW},
    {param::alveolous_open, "alveolous_open", uint8, RW},
    {param::iq_test, "iq_test", uint8, RW},
    {param::dcc_set, "dcc_set", float32, RW},
});

constexpr auto kHostToolTable = std::to_array<ParamInfo>({
    {host_param::mechOffset, "host.mechOffset", float32, R},
    {host_param::mechPos, "host.mechPos", float32, R},
    {host_param::mechVel, "host.mechVel", float32, R},
    {host_param::torque_fdb, "host.torque_fdb", float32, R},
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

std::span<const ParamInfo> host_tool_parameters() {
  return kHostToolTable;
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

std::uint32_t can_timeout_ticks(double seconds) {
  const double ticks = std::round(seconds / std::chrono::duration<double>(kCanTimeoutTick).count());
  return ticks < 1.0 ? 1u : static_cast<std::uint32_t>(ticks);
}

}  // namespace bytewrist::robstride
