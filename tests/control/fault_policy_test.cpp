#include "bytewrist/control/fault_policy.hpp"

#include <gtest/gtest.h>

#include <string>

#include "bytewrist/robstride/drive_setup.hpp"
#include "bytewrist/robstride/faults.hpp"

namespace bytewrist::control {
namespace {

using std::chrono::milliseconds;
// The tests' times, in milliseconds from an arbitrary origin.
constexpr MonotonicTime at_ms(int ms) {
  return MonotonicTime{} + milliseconds(ms);
}
constexpr FaultLimits kLimits{milliseconds(20), 5, 16};

MotorObservations healthy(MonotonicTime now) {
  MotorObservations motors{};
  for (auto& m : motors) {
    m.seen = true;
    m.last_feedback = now;
    m.mode = robstride::MotorMode::run;
  }
  return motors;
}

TEST(FaultPolicy, FindsNothingWhenAllMotorsAnswerWithoutFaults) {
  EXPECT_FALSE(check_motors(healthy(at_ms(100)), BusHealth::ok, kLimits, at_ms(100)));
}

TEST(FaultPolicy, LatchesStatusFaultBitsOfOneMotorWithItsIndex) {
  auto motors = healthy(at_ms(0));
  motors[1].status_faults = robstride::status_fault::over_temperature;
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::motor_fault_bits);
  EXPECT_EQ(fault->motor, 1);
  EXPECT_EQ(fault->bits, robstride::status_fault::over_temperature);
}

TEST(FaultPolicy, LatchesATypeTwentyOneFaultWord) {
  auto motors = healthy(at_ms(0));
  motors[2].fault_word = robstride::fault_word::driver_chip;
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::motor_fault_bits);
  EXPECT_EQ(fault->motor, 2);
}

TEST(FaultPolicy, NamesAFaultWordByTheFaultWordsOwnBits) {
  // Fault-word bit 0 is over-temperature; status bit 0 would be under-voltage.
  auto motors = healthy(at_ms(0));
  motors[0].fault_word = robstride::fault_word::over_temperature;
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  const std::string text = fault->describe({1, 2, 3});
  EXPECT_NE(text.find("over_temperature"), std::string::npos) << text;
  EXPECT_EQ(text.find("under_voltage"), std::string::npos) << text;
}

TEST(FaultPolicy, NamesStatusFaultBitsByTheStatusFramesBits) {
  auto motors = healthy(at_ms(0));
  motors[1].status_faults = robstride::status_fault::under_voltage;
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  const std::string text = fault->describe({1, 2, 3});
  EXPECT_NE(text.find("under_voltage"), std::string::npos) << text;
}

TEST(FaultPolicy, DeclaresAMotorSilentPastTheFeedbackTimeout) {
  auto motors = healthy(at_ms(0));
  motors[0].last_feedback = at_ms(0);
  motors[1].last_feedback = at_ms(30);
  motors[2].last_feedback = at_ms(30);
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(30));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::motor_silent);
  EXPECT_EQ(fault->motor, 0);
}

TEST(FaultPolicy, ToleratesFeedbackJustInsideTheTimeout) {
  EXPECT_FALSE(check_motors(healthy(at_ms(0)), BusHealth::ok, kLimits, at_ms(20)));
}

TEST(FaultPolicy, DeclaresAMotorNeverHeardFromSilent) {
  auto motors = healthy(at_ms(0));
  motors[2].seen = false;
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::motor_silent);
  EXPECT_EQ(fault->motor, 2);
}

TEST(FaultPolicy, LatchesRepliesMissingAfterTooManyInARow) {
  auto motors = healthy(at_ms(0));
  for (int i = 0; i < 6; ++i) record_reply(motors[1], false);
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::replies_missing);
  EXPECT_EQ(fault->motor, 1);
}

TEST(FaultPolicy, LatchesRepliesMissingWhenTooManyOfTheRecentWindowAreLost) {
  auto motors = healthy(at_ms(0));
  // Every other reply lost: never many in a row, but half the window.
  for (int i = 0; i < 64; ++i) record_reply(motors[0], i % 2 == 0);
  EXPECT_LE(motors[0].misses_in_a_row, 1u);
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::replies_missing);
}

TEST(FaultPolicy, LeavesAMotorThatStoppedAnsweringToTheSilenceAndInARowRules) {
  auto motors = healthy(at_ms(0));
  for (int i = 0; i < 64; ++i) record_reply(motors[0], false);
  const FaultLimits lenient{milliseconds(20), 100, 16};
  EXPECT_FALSE(check_motors(motors, BusHealth::ok, lenient, at_ms(0)));
}

TEST(FaultPolicy, ToleratesAnOccasionalLostReply) {
  auto motors = healthy(at_ms(0));
  for (int i = 0; i < 64; ++i) record_reply(motors[0], i % 16 != 0);
  EXPECT_FALSE(check_motors(motors, BusHealth::ok, kLimits, at_ms(0)));
  EXPECT_EQ(motors[0].total_misses, 4u);
}

TEST(FaultPolicy, TreatsBusOffAsAFault) {
  const auto fault = check_motors(healthy(at_ms(0)), BusHealth::bus_off, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::bus_off);
}

TEST(FaultPolicy, TreatsInterfaceLossAsAFault) {
  const auto fault = check_motors(healthy(at_ms(0)), BusHealth::interface_lost, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::interface_lost);
}

TEST(FaultPolicy, DetectsAMotorThatLeftRunMode) {
  auto motors = healthy(at_ms(0));
  motors[2].mode = robstride::MotorMode::reset;
  const auto fault = check_run_mode(motors, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::left_run_mode);
  EXPECT_EQ(fault->motor, 2);
}

TEST(FaultPolicy, LatchesPositionAmbiguousForAMotorWhoseTurnCountIsLost) {
  auto motors = healthy(at_ms(0));
  motors[1].position_doubt = robstride::PositionDoubt::reports_interrupted;
  const auto fault = check_motors(motors, BusHealth::ok, kLimits, at_ms(0));
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->kind, FaultKind::position_ambiguous);
  EXPECT_EQ(fault->motor, 1);
  EXPECT_EQ(fault->bits, static_cast<std::uint32_t>(robstride::PositionDoubt::reports_interrupted));
}

TEST(FaultReason, SaysWhichMotorLostItsTurnCountAndWhy) {
  const FaultReason interrupted{
      FaultKind::position_ambiguous, 0,
      static_cast<std::uint32_t>(robstride::PositionDoubt::reports_interrupted)};
  const std::string silence = interrupted.describe({1, 2, 3});
  EXPECT_EQ(silence.rfind("position_ambiguous: motor 1 (id 1): its position reports stopped", 0),
            0u)
      << silence;
  EXPECT_NE(silence.find("its turn count is lost"), std::string::npos) << silence;
  const FaultReason jumped{FaultKind::position_ambiguous, 2,
                           static_cast<std::uint32_t>(robstride::PositionDoubt::implausible_jump)};
  const std::string jump = jumped.describe({1, 2, 3});
  EXPECT_NE(jump.find("motor 3 (id 3): its reported position jumped further than it can move"),
            std::string::npos)
      << jump;
}

TEST(FaultLatch, KeepsTheFirstReason) {
  FaultLatch latch;
  EXPECT_TRUE(latch.latch(FaultReason{FaultKind::motor_silent, 0, 0, at_ms(1)}));
  EXPECT_FALSE(latch.latch(FaultReason{FaultKind::bus_off, -1, 0, at_ms(2)}));
  ASSERT_TRUE(latch.reason());
  EXPECT_EQ(latch.reason()->kind, FaultKind::motor_silent);
}

TEST(FaultLatch, RefusesToClearWhileTheCauseRemains) {
  FaultLatch latch;
  latch.latch(FaultReason{FaultKind::motor_silent, 0, 0, at_ms(1)});
  EXPECT_FALSE(latch.clear(FaultReason{FaultKind::motor_silent, 0, 0, at_ms(5)}));
  EXPECT_TRUE(latch.latched());
}

TEST(FaultLatch, ClearsOnceTheCauseIsGone) {
  FaultLatch latch;
  latch.latch(FaultReason{FaultKind::motor_silent, 0, 0, at_ms(1)});
  EXPECT_TRUE(latch.clear(std::nullopt));
  EXPECT_FALSE(latch.latched());
}

TEST(FaultReason, DescribesTheMotorAndNamesItsFaultBits) {
  const FaultReason reason{FaultKind::motor_fault_bits, 1,
                           robstride::status_fault::over_temperature, at_ms(0)};
  const std::string text = reason.describe({11, 12, 13});
  EXPECT_NE(text.find("motor 2 (id 12)"), std::string::npos) << text;
  EXPECT_NE(text.find("over_temperature"), std::string::npos) << text;
}

}  // namespace
TEST(FaultPolicy, AChangedWatchdogReadBackSaysAMotorRestartedUnlessItIsKnown) {
  MotorObservations motors{};
  const MonotonicTime now{};
  EXPECT_FALSE(check_restarted(motors, {}, now));
  motors[1].setup_contradicted = std::uint8_t{1} << robstride::kCanTimeoutSetting;
  motors[2].setup_contradicted = std::uint8_t{1} << 2;  // the torque limit: no restart sign
  const auto found = check_restarted(motors, {}, now);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->kind, FaultKind::motor_restarted);
  EXPECT_EQ(found->motor, 1);
  EXPECT_FALSE(check_restarted(motors, {false, true, false}, now));
}

TEST(FaultPolicy, DescribesARestartAndEachRefusalOverItsZeroWithWhatToDo) {
  const std::array<int, 3> ids{1, 2, 3};
  FaultReason r{FaultKind::motor_restarted, 1, restart_bits(RestartSign::watchdog_lost)};
  EXPECT_EQ(r.describe(ids).rfind("motor_restarted: motor 2 (id 2): it came back from a power "
                                  "cycle or reset (its canTimeout read back changed",
                                  0),
            0u);
  r.bits = restart_bits(RestartSign::zero_not_stored);
  EXPECT_NE(r.describe(ids).find("its zero is not stored (zero_stored is false"),
            std::string::npos);
  EXPECT_NE(r.describe(ids).find("re-home it with the commissioning verbs"), std::string::npos);
  r.bits = restart_bits(RestartSign::zero_moved, 250);
  EXPECT_NE(r.describe(ids).find("0.250 rad away from its last known position"), std::string::npos);
}

TEST(FaultPolicy, DescribesAnEnableFailedOverASettingByItsName) {
  const FaultReason r{FaultKind::enable_failed, 0, 2};
  EXPECT_EQ(r.describe({1, 2, 3}),
            "enable_failed: motor 1 (id 1): it did not confirm the canTimeout written at the "
            "enable (its read-back did not show the value within timeouts.startup)");
}

}  // namespace bytewrist::control
