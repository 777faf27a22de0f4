#include "bytewrist/emu/fault_injection.hpp"

#include <gtest/gtest.h>

namespace bytewrist::emu {
namespace {

using Kind = Injection::Kind;

TEST(FaultInjection, ParsesSilentWithAndWithoutOnOff) {
  EXPECT_EQ(parse_injection("silent 2")->kind, Kind::silent);
  EXPECT_TRUE(parse_injection("silent 2")->on);
  EXPECT_FALSE(parse_injection("silent 2 off")->on);
  EXPECT_EQ(parse_injection("silent 2")->motor, 2);
}

TEST(FaultInjection, ParsesDurationsWithTheirUnits) {
  EXPECT_EQ(parse_injection("late 2 5ms")->duration, std::chrono::milliseconds(5));
  EXPECT_EQ(parse_injection("jitter 1 300us")->duration, std::chrono::microseconds(300));
  EXPECT_EQ(parse_injection("late 1 0.5s")->duration, std::chrono::milliseconds(500));
}

TEST(FaultInjection, RejectsADurationWithoutAUnit) {
  EXPECT_FALSE(parse_injection("late 2 5").has_value());
}

TEST(FaultInjection, ParsesADropFractionAndRejectsOneAboveOne) {
  EXPECT_DOUBLE_EQ(parse_injection("drop 3 0.05")->value, 0.05);
  EXPECT_FALSE(parse_injection("drop 3 1.5").has_value());
}

TEST(FaultInjection, ParsesEachFaultKind) {
  EXPECT_EQ(parse_injection("fault 1 over_temperature")->fault, InjectedFault::over_temperature);
  EXPECT_EQ(parse_injection("fault 1 over_current")->fault, InjectedFault::over_current);
  EXPECT_EQ(parse_injection("fault 1 under_voltage")->fault, InjectedFault::under_voltage);
  EXPECT_EQ(parse_injection("fault 1 encoder")->fault, InjectedFault::encoder);
  EXPECT_FALSE(parse_injection("fault 1 gremlins").has_value());
}

TEST(FaultInjection, ParsesResetWithItsMotorAndNothingElse) {
  EXPECT_EQ(parse_injection("reset 3")->kind, Kind::reset);
  EXPECT_EQ(parse_injection("reset 3")->motor, 3);
  EXPECT_EQ(parse_injection("reset 3 now").error().message(), "usage: reset ID");
}

TEST(FaultInjection, ParsesJamWithAndWithoutOnOff) {
  EXPECT_EQ(parse_injection("jam 2")->kind, Kind::jam);
  EXPECT_TRUE(parse_injection("jam 2")->on);
  EXPECT_FALSE(parse_injection("jam 2 off")->on);
  EXPECT_EQ(parse_injection("jam 2 now").error().message(), "usage: jam ID [on|off]");
}

TEST(FaultInjection, ParsesAllAsEveryMotor) {
  EXPECT_EQ(parse_injection("clear all")->motor, -1);
}

TEST(FaultInjection, RejectsAMotorIdAbove127) {
  EXPECT_FALSE(parse_injection("silent 128").has_value());
}

TEST(FaultInjection, ParsesProtocolAndBlackout) {
  EXPECT_TRUE(parse_injection("protocol 1 mit")->on);
  EXPECT_FALSE(parse_injection("protocol 1 private")->on);
  EXPECT_TRUE(parse_injection("blackout-after-zero on")->on);
  EXPECT_EQ(parse_injection("blackout-after-zero on")->motor, -1);
}

TEST(FaultInjection, RejectsAnUnknownVerbWithAMessageNamingIt) {
  const auto parsed = parse_injection("explode 1");
  ASSERT_FALSE(parsed.has_value());
  EXPECT_EQ(parsed.error().code, InjectionErrc::kUnknownVerb);
  EXPECT_EQ(parsed.error().message(), "unknown injection 'explode'");
}

TEST(FaultInjection, ParsesAPowerCycleAndADriveByItsPlace) {
  const auto cycle = parse_injection("power_cycle #2");
  ASSERT_TRUE(cycle);
  EXPECT_EQ(cycle->kind, Injection::Kind::power_cycle);
  EXPECT_EQ(cycle->slot, 1);
  EXPECT_EQ(parse_injection("silent #0").error().code, InjectionErrc::kBadMotor);
  EXPECT_EQ(parse_injection("power_cycle 1 now").error().code, InjectionErrc::kBadArguments);
}

TEST(FaultInjection, TellsAMalformedArgumentFromABadMotorAndAnUnknownFault) {
  EXPECT_EQ(parse_injection("drop 1 2").error().code, InjectionErrc::kBadArguments);
  EXPECT_EQ(parse_injection("drop 1 2").error().message(), "usage: drop ID FRACTION (0..1)");
  EXPECT_EQ(parse_injection("late 1 5").error().message(),
            "usage: late ID DURATION (e.g. 5ms, 300us; at most 60s)");
  EXPECT_EQ(parse_injection("drop x 0.5").error().code, InjectionErrc::kBadMotor);
  EXPECT_EQ(parse_injection("drop x 0.5").error().message(),
            "'drop' needs a motor ID 0..127, 'all' or '#N'");
  EXPECT_EQ(parse_injection("fault 1 melt").error().code, InjectionErrc::kUnknownFault);
  EXPECT_NE(parse_injection("fault 1 melt").error().message().find("'melt'"), std::string::npos);
  EXPECT_EQ(parse_injection("  ").error().code, InjectionErrc::kEmpty);
}

TEST(FaultInjection, RejectsANonFinitePosition) {
  EXPECT_FALSE(parse_injection("position 1 nan").has_value());
}

}  // namespace
}  // namespace bytewrist::emu
