#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

TEST(Faults, NamesTheSixStatusBitsInIdentifierOrder) {
  // Identifier bits 16..21 (docs/robstride-protocol.md §4).
  const char* names[] = {"under_voltage",    "over_current",   "over_temperature",
                         "magnetic_encoder", "stall_overload", "not_calibrated"};
  for (int bit = 0; bit < 6; ++bit) {
    EXPECT_EQ(bit_name(status_fault_names(), 1u << bit), names[bit]) << bit;
  }
}

TEST(Faults, ReadsEachStatusFaultBitFromTheIdentifier) {
  for (int bit = 0; bit < 6; ++bit) {
    CanFrame f = test::frame("028001FD#7FFF7FFF7FFF00F0");
    f.id |= 1u << (16 + bit);
    const auto decoded = decode_feedback(f, test::rs03());
    ASSERT_TRUE(decoded.has_value());
    EXPECT_EQ(decoded->faults, 1u << bit);
    EXPECT_EQ(decoded->mode, MotorMode::run);
  }
}

TEST(Faults, NamesTheFaultWordBitsOfTheManual) {
  EXPECT_EQ(bit_name(fault_word_names(), fault_word::over_temperature), "over_temperature");
  EXPECT_EQ(bit_name(fault_word_names(), fault_word::stall_overload), "stall_overload");
  EXPECT_EQ(bit_name(fault_word_names(), fault_word::a_phase_over_current), "a_phase_over_current");
  EXPECT_EQ(fault_word_names().size(), 11u);
}

TEST(Faults, NamesAnUndocumentedBitByItsNumber) {
  EXPECT_EQ(bit_name(fault_word_names(), 1u << 6), "bit_6");
  EXPECT_EQ(bit_name(warning_word_names(), 1u << 31), "bit_31");
}

TEST(Faults, VisitsTheNamesOfTheSetBitsLowestFirst) {
  std::vector<std::string_view> names;
  for_each_bit_name(fault_word_names(),
                    fault_word::stall_overload | fault_word::driver_chip | 1u << 31,
                    [&names](std::string_view name) { names.push_back(name); });
  EXPECT_EQ(names, (std::vector<std::string_view>{"driver_chip", "stall_overload", "bit_31"}));
}

TEST(Faults, JoinsTheNamesOfTheSetBitsWithCommas) {
  EXPECT_EQ(
      bit_names(status_fault_names(), status_fault::under_voltage | status_fault::over_temperature),
      "under_voltage,over_temperature");
  EXPECT_EQ(bit_names(status_fault_names(), 0), "");
}

TEST(Faults, ReadsTheFaultAndWarningWordsLittleEndian) {
  const auto decoded = decode(test::frame("150001FD#0100010001000000"), test::rs03());
  ASSERT_TRUE(decoded.has_value());
  const auto& report = std::get<FaultReport>(*decoded);
  EXPECT_EQ(report.faults, fault_word::over_temperature | fault_word::a_phase_over_current);
  EXPECT_EQ(report.warnings, warning_word::over_temperature);
}

}  // namespace
}  // namespace bytewrist::robstride
