#include "bytewrist/robstride/faults.hpp"

#include <array>
#include <bit>

namespace bytewrist::robstride {

namespace {

constexpr std::array<NamedBit, 6> kStatusFaults{{
    {status_fault::under_voltage, "under_voltage"},
    {status_fault::over_current, "over_current"},
    {status_fault::over_temperature, "over_temperature"},
    {status_fault::magnetic_encoder, "magnetic_encoder"},
    {status_fault::stall_overload, "stall_overload"},
    {status_fault::not_calibrated, "not_calibrated"},
}};

constexpr std::array<NamedBit, 11> kFaultWord{{
    {fault_word::over_temperature, "over_temperature"},
    {fault_word::driver_chip, "driver_chip"},
    {fault_word::under_voltage, "under_voltage"},
    {fault_word::over_voltage, "over_voltage"},
    {fault_word::b_phase_over_current, "b_phase_over_current"},
    {fault_word::c_phase_over_current, "c_phase_over_current"},
    {fault_word::not_calibrated, "not_calibrated"},
    {fault_word::hardware_identification, "hardware_identification"},
    {fault_word::position_initialization, "position_initialization"},
    {fault_word::stall_overload, "stall_overload"},
    {fault_word::a_phase_over_current, "a_phase_over_current"},
}};

constexpr std::array<NamedBit, 1> kWarningWord{{
    {warning_word::over_temperature, "over_temperature"},
}};

constexpr std::array<std::string_view, 32> kUnnamedBits{
    "bit_0",  "bit_1",  "bit_2",  "bit_3",  "bit_4",  "bit_5",  "bit_6",  "bit_7",
    "bit_8",  "bit_9",  "bit_10", "bit_11", "bit_12", "bit_13", "bit_14", "bit_15",
    "bit_16", "bit_17", "bit_18", "bit_19", "bit_20", "bit_21", "bit_22", "bit_23",
    "bit_24", "bit_25", "bit_26", "bit_27", "bit_28", "bit_29", "bit_30", "bit_31"};

}  // namespace

std::span<const NamedBit> status_fault_names() {
  return kStatusFaults;
}
std::span<const NamedBit> fault_word_names() {
  return kFaultWord;
}
std::span<const NamedBit> warning_word_names() {
  return kWarningWord;
}

std::string_view bit_name(std::span<const NamedBit> table, std::uint32_t mask) {
  for (const NamedBit& bit : table) {
    if (bit.mask == mask) return bit.name;
  }
  if (std::has_single_bit(mask)) return kUnnamedBits[std::countr_zero(mask)];
  return "bits";
}

std::string bit_names(std::span<const NamedBit> table, std::uint32_t bits) {
  std::string out;
  for_each_bit_name(table, bits, [&out](std::string_view name) {
    if (!out.empty()) out += ',';
    out += name;
  });
  return out;
}

}  // namespace bytewrist::robstride
