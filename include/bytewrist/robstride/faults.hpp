// Fault and warning bits by name: the six fault bits of a type-2/24 status identifier
// (docs/robstride-protocol.md §4) and the fault and warning words of a type-21 frame (§7).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace bytewrist::robstride {

// The status faults, as bits of Feedback::faults (identifier bits 16..21 shifted down by 16).
namespace status_fault {
inline constexpr std::uint8_t under_voltage = 1u << 0;     // id bit 16
inline constexpr std::uint8_t over_current = 1u << 1;      // id bit 17: three-phase current fault
inline constexpr std::uint8_t over_temperature = 1u << 2;  // id bit 18
inline constexpr std::uint8_t magnetic_encoder = 1u << 3;  // id bit 19
inline constexpr std::uint8_t stall_overload = 1u << 4;    // id bit 20
inline constexpr std::uint8_t not_calibrated = 1u << 5;    // id bit 21
inline constexpr std::uint8_t all = 0x3F;
}  // namespace status_fault

// The type-21 fault word (bytes 0..3) bits.
namespace fault_word {
inline constexpr std::uint32_t over_temperature = 1u << 0;
inline constexpr std::uint32_t driver_chip = 1u << 1;
inline constexpr std::uint32_t under_voltage = 1u << 2;
inline constexpr std::uint32_t over_voltage = 1u << 3;
inline constexpr std::uint32_t b_phase_over_current = 1u << 4;
inline constexpr std::uint32_t c_phase_over_current = 1u << 5;
inline constexpr std::uint32_t not_calibrated = 1u << 7;
inline constexpr std::uint32_t hardware_identification = 1u << 8;
inline constexpr std::uint32_t position_initialization = 1u << 9;
inline constexpr std::uint32_t stall_overload = 1u << 14;
inline constexpr std::uint32_t a_phase_over_current = 1u << 16;
}  // namespace fault_word

// The type-21 warning word (bytes 4..7) bits.
namespace warning_word {
inline constexpr std::uint32_t over_temperature = 1u << 0;
}  // namespace warning_word

struct NamedBit {
  std::uint32_t mask;
  std::string_view name;  // snake_case, e.g. "over_temperature"
};

std::span<const NamedBit> status_fault_names();
std::span<const NamedBit> fault_word_names();
std::span<const NamedBit> warning_word_names();

// The name of a single-bit mask: the table's name, "bit_N" for a bit the manual does not name,
// "bits" for a mask of several bits.
std::string_view bit_name(std::span<const NamedBit> table, std::uint32_t mask);

// Calls visit(name) for every bit set in `bits`, lowest first, named as bit_name() names it. Does
// not allocate: the names are the tables'.
template <class Visit>
void for_each_bit_name(std::span<const NamedBit> table, std::uint32_t bits, Visit&& visit) {
  for (std::uint32_t bit = 0; bit < 32; ++bit) {
    const std::uint32_t mask = std::uint32_t{1} << bit;
    if (bits & mask) visit(bit_name(table, mask));
  }
}

// The names of the bits set in `bits`, comma-separated, e.g. "under_voltage,over_temperature"; ""
// for none.
std::string bit_names(std::span<const NamedBit> table, std::uint32_t bits);

}  // namespace bytewrist::robstride
