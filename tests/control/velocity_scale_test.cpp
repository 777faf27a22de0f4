// The velocity-scale check: a drive whose velocity field is encoded with a range `ratio` times the
// model's reports true_velocity / ratio; the fit and the run-time estimator must give `ratio` back
// from the replies alone, with quantised positions, noisy velocities and jittered arrival times.
#include "bytewrist/control/velocity_scale.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace bytewrist::control {
namespace {

struct Noise {
  double velocity = 0;  // rad/s, standard deviation
  double jitter = 0;    // s, arrival-time jitter (uniform, 0..jitter)
};

// The 16-bit position field over ±12.57 rad, as a drive reports it.
double quantised(double position) {
  const double step = 2 * 12.57 / 65535.0;
  return std::floor(position / step) * step;
}

// The commissioning sweep: amplitude·sin(2πt/T) with a peak speed of `speed`, one period.
double sweep(double t, double amplitude, double speed, double* rate) {
  const double w = speed / amplitude;
  *rate = amplitude * w * std::cos(w * t);
  return amplitude * std::sin(w * t);
}

std::vector<MotionSample> sweep_replies(double ratio, Noise noise, double rate_hz = 200,
                                        double start = 0.3) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> velocity_noise(0, noise.velocity > 0 ? noise.velocity : 1);
  std::uniform_real_distribution<double> jitter(0, noise.jitter > 0 ? noise.jitter : 1);
  std::vector<MotionSample> samples;
  for (int i = 0; i * (1.0 / rate_hz) <= 2 * M_PI * 0.1 / 0.5; ++i) {
    // The drive samples on its own clock; the host stamps the reply when it arrives.
    const double sampled = i / rate_hz;
    const double arrived = sampled + (noise.jitter > 0 ? jitter(random) : 0);
    double v = 0;
    const double p = start + sweep(sampled, 0.1, 0.5, &v);
    const double reported_v = v / ratio + (noise.velocity > 0 ? velocity_noise(random) : 0);
    samples.push_back({arrived, quantised(p), reported_v});
  }
  return samples;
}

TEST(VelocityScaleRatio, IsOneWhenTheVelocityMatchesThePositionsRate) {
  const auto fit = velocity_scale_ratio(sweep_replies(1.0, {}));
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->ratio, 1.0, 0.01);
  EXPECT_NEAR(fit->travel, 0.2, 0.005);
  EXPECT_TRUE(velocity_scale_agrees(fit->ratio));
}

TEST(VelocityScaleRatio, FindsADriveEncodingWithTheSdksSmallerRange) {
  const auto fit = velocity_scale_ratio(sweep_replies(0.66, {}));
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->ratio, 0.66, 0.0066);
  EXPECT_FALSE(velocity_scale_agrees(fit->ratio));
}

TEST(VelocityScaleRatio, FindsADriveEncodingWithALargerRange) {
  const auto fit = velocity_scale_ratio(sweep_replies(1.5, {}));
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->ratio, 1.5, 0.015);
  EXPECT_FALSE(velocity_scale_agrees(fit->ratio));
}

TEST(VelocityScaleRatio, HoldsWithNoisyVelocitiesAndJitteredArrivals) {
  // 0.05 rad/s of noise is a tenth of the ramp's speed; 2 ms of jitter is 40 % of the interval.
  for (const double ratio : {1.0, 0.66, 1.5}) {
    const auto fit = velocity_scale_ratio(sweep_replies(ratio, {0.05, 0.002}));
    ASSERT_TRUE(fit) << ratio;
    EXPECT_NEAR(fit->ratio, ratio, 0.03 * ratio) << ratio;
    EXPECT_EQ(velocity_scale_agrees(fit->ratio), ratio == 1.0) << ratio;
  }
}

TEST(VelocityScaleRatio, RefusesTooFewSamples) {
  auto samples = sweep_replies(1.0, {});
  samples.resize(kMinScaleSamples - 1);
  const auto fit = velocity_scale_ratio(samples);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().kind, VelocityScaleErrorKind::too_few_samples);
}

TEST(VelocityScaleRatio, RefusesAMotorThatDidNotMove) {
  std::vector<MotionSample> samples;
  for (int i = 0; i < 100; ++i) samples.push_back({i * 0.005, 0.3, 0.001 * (i % 3 - 1)});
  const auto fit = velocity_scale_ratio(samples);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().kind, VelocityScaleErrorKind::no_motion);
}

TEST(VelocityScaleRatio, RefusesAPositionThatMovedWithNoReportedVelocity) {
  auto samples = sweep_replies(1.0, {});
  for (auto& s : samples) s.velocity = 0;
  const auto fit = velocity_scale_ratio(samples);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().kind, VelocityScaleErrorKind::no_reported_velocity);
}

// A motor moving back and forth ±0.3 rad at up to 2 rad/s, replying at 500 Hz.
void feed(VelocityScaleEstimator& estimator, double ratio, double seconds, double t0 = 0) {
  std::mt19937_64 random(11);
  std::normal_distribution<double> velocity_noise(0, 0.05);
  for (int i = 0; i * 0.002 < seconds; ++i) {
    const double t = t0 + i * 0.002;
    const double p = 0.3 * std::sin(2 * M_PI * 0.5 * t);
    const double v = 0.3 * 2 * M_PI * 0.5 * std::cos(2 * M_PI * 0.5 * t);
    estimator.observe(t, quantised(p), v / ratio + velocity_noise(random));
  }
}

TEST(VelocityScaleEstimator, IsUnknownBeforeTheMotorHasMoved) {
  VelocityScaleEstimator estimator;
  for (int i = 0; i < 5000; ++i) estimator.observe(i * 0.002, 0.1, 0.0);
  EXPECT_FALSE(estimator.known());
  EXPECT_FALSE(estimator.persistently_off());
}

TEST(VelocityScaleEstimator, AgreesWithAMotorWhoseRangesMatch) {
  VelocityScaleEstimator estimator;
  feed(estimator, 1.0, 10);
  ASSERT_TRUE(estimator.known());
  EXPECT_NEAR(estimator.ratio(), 1.0, 0.03);
  EXPECT_FALSE(estimator.persistently_off());
}

TEST(VelocityScaleEstimator, WarnsOfADriveWithOtherRangesOnlyOnceItPersists) {
  VelocityScaleEstimator estimator;
  feed(estimator, 0.66, 0.5);  // a few windows only
  EXPECT_FALSE(estimator.persistently_off());
  feed(estimator, 0.66, 10, 0.5);
  ASSERT_TRUE(estimator.known());
  EXPECT_NEAR(estimator.ratio(), 0.66, 0.03);
  EXPECT_TRUE(estimator.persistently_off());
}

TEST(VelocityScaleEstimator, ClearsTheWarningWhenTheRatioComesBack) {
  VelocityScaleEstimator estimator;
  feed(estimator, 1.5, 10);
  ASSERT_TRUE(estimator.persistently_off());
  feed(estimator, 1.0, 20, 10);
  EXPECT_NEAR(estimator.ratio(), 1.0, 0.03);
  EXPECT_FALSE(estimator.persistently_off());
}

TEST(VelocityScaleEstimator, DropsAWindowThatSpansAGapInTheReplies) {
  // The motor slows down while no reply comes: were the gap integrated, the velocity before it
  // would stand for the whole gap (0.2 rad against the 0.05 rad moved) and the ratio would be off.
  VelocityScaleEstimator estimator;
  double t = 0, p = 0;
  for (int window = 0; window < 40; ++window) {
    for (int i = 0; i < 30; ++i, t += 0.002, p += 0.002) estimator.observe(t, p, 1.0);
    t += 0.2;
    p += 0.05;
  }
  ASSERT_TRUE(estimator.known());
  EXPECT_NEAR(estimator.ratio(), 1.0, 0.05);
}

}  // namespace
}  // namespace bytewrist::control
