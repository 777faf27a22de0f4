// The run-time gains rule: a factor either way of the configured gains, the upper ends cut at the
// model's maxima, every refusal naming the motor, the gain and its bounds.
#include "bytewrist/control/gain_bounds.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace bytewrist::control {
namespace {

// RS05: Kp up to 500, Kd up to 5.
constexpr double kModelKp = 500.0, kModelKd = 5.0;

TEST(GainBounds, AreTheFactorEitherWayOfTheConfiguredGains) {
  const GainBounds b = gain_bounds(20.0, 0.4, 2.0, kModelKp, kModelKd);
  EXPECT_DOUBLE_EQ(b.kp_min, 10.0);
  EXPECT_DOUBLE_EQ(b.kp_max, 40.0);
  EXPECT_DOUBLE_EQ(b.kd_min, 0.2);
  EXPECT_DOUBLE_EQ(b.kd_max, 0.8);
}

TEST(GainBounds, StopAtTheModelsMaxima) {
  const GainBounds b = gain_bounds(300.0, 4.0, 2.0, kModelKp, kModelKd);
  EXPECT_DOUBLE_EQ(b.kp_max, 500.0);
  EXPECT_DOUBLE_EQ(b.kd_max, 5.0);
}

TEST(GainBounds, AFactorOfOneAllowsTheConfiguredGainsOnly) {
  const GainBounds b = gain_bounds(20.0, 0.4, 1.0, kModelKp, kModelKd);
  EXPECT_TRUE(check_gains(b, 0, 20.0, 0.4));
  EXPECT_FALSE(check_gains(b, 0, 20.5, 0.4));
}

TEST(CheckGains, AcceptsGainsWithinTheBoundsTheirEndsIncluded) {
  const GainBounds b = gain_bounds(20.0, 0.4, 2.0, kModelKp, kModelKd);
  EXPECT_TRUE(check_gains(b, 0, 10.0, 0.2));
  EXPECT_TRUE(check_gains(b, 1, 40.0, 0.8));
  EXPECT_TRUE(check_gains(b, 2, 25.0, 0.5));
}

TEST(CheckGains, RefusesAKpOutsideNamingTheMotorAndTheBounds) {
  const GainBounds b = gain_bounds(20.0, 0.4, 2.0, kModelKp, kModelKd);
  const auto refused = check_gains(b, 1, 50.0, 0.4);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, GainsErrc::kKpOutside);
  EXPECT_EQ(refused.error().message(),
            "motor 2: kp 50 is outside [10, 40] N·m/rad (control.tuning_factor of the configured "
            "gain, within the model's range)");
}

TEST(CheckGains, RefusesAKdBelowItsBound) {
  const GainBounds b = gain_bounds(20.0, 0.4, 2.0, kModelKp, kModelKd);
  const auto refused = check_gains(b, 2, 20.0, 0.1);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, GainsErrc::kKdOutside);
  EXPECT_EQ(refused.error().motor, 2);
  EXPECT_DOUBLE_EQ(refused.error().low, 0.2);
}

TEST(CheckGains, RefusesNonFiniteGains) {
  const GainBounds b = gain_bounds(20.0, 0.4, 2.0, kModelKp, kModelKd);
  EXPECT_FALSE(check_gains(b, 0, std::numeric_limits<double>::quiet_NaN(), 0.4));
  EXPECT_FALSE(check_gains(b, 0, 20.0, std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace bytewrist::control
