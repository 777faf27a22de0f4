// Whether a drive's reported velocity matches the rate of its reported position: the check that the
// velocity range the host decodes with (the config's `model`, robstride/models.hpp) is the one the
// drive encodes with. A drive that uses other ranges (e.g. those of the vendor's Python SDK)
// reports its velocity scaled by the ratio of the two ranges, while its position stays right.
//
// The ratio is (rate of the reported position) / (reported velocity), i.e. the drive's velocity
// range over the model's: 1 when they agree, 0.66 for a drive encoding with ±33 rad/s decoded as
// ±50 rad/s. Pure: samples and times come in as arguments; no clock, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::control {

// One status reply of a motor: when it arrived and what it reported.
struct MotionSample {
  double t = 0;         // s, increasing
  double position = 0;  // rad, as reported
  double velocity = 0;  // rad/s, as reported
};

enum class VelocityScaleErrorKind : std::uint8_t {
  too_few_samples,       // fewer than kMinScaleSamples
  no_motion,             // the position moved less than kMinScaleTravel
  no_reported_velocity,  // the position moved, yet the reported velocity stayed at zero
};

struct VelocityScaleError {
  VelocityScaleErrorKind kind;
  std::string_view message() const;
};

inline constexpr std::size_t kMinScaleSamples = 10;
inline constexpr double kMinScaleTravel = 0.01;  // rad, peak to peak

struct VelocityScaleFit {
  double ratio = 0;     // rate of the position / reported velocity
  double travel = 0;    // rad, peak to peak of the position
  double residual = 0;  // rad, RMS of the position about the fit
  std::size_t samples = 0;
};

// Fits position(t) = p0 + ratio · ∫ velocity dt (trapezoids over the sample times) by least
// squares over all samples. Integrating the velocity instead of differencing the position keeps
// the fit insensitive to the position's quantisation and to the noise and timing jitter of single
// samples.
Expected<VelocityScaleFit, VelocityScaleError> velocity_scale_ratio(
    std::span<const MotionSample> samples);

// Whether a ratio says the ranges agree (within ±10 %: the ranges that differ between the manual
// and the SDK differ by 1.5x or more).
bool velocity_scale_agrees(double ratio);

// The same ratio kept up to date from a moving motor's replies, for the control loop: one call per
// reply, no allocation, no clock. The reported velocity is integrated over windows of at least
// kWindowTravel of position travel; each window's travel against its integral updates an
// exponentially forgetting least-squares ratio. A window that takes too long (the motor barely
// moves) or spans a gap in the replies is dropped and restarted.
class VelocityScaleEstimator {
 public:
  static constexpr double kWindowTravel = 0.05;  // rad
  static constexpr double kMaxWindow = 2.0;      // s
  static constexpr double kMaxGap = 0.05;        // s between two replies
  static constexpr double kForgetting = 0.9;     // per window
  static constexpr int kWindowsToKnow = 8;       // windows before the ratio is reported
  static constexpr int kWindowsToWarn = 16;      // windows in a row with the ratio off
  static constexpr double kWarnBand = 1.25;      // off: ratio above 1.25 or below 1/1.25

  void observe(double t, double position, double velocity) noexcept;

  bool known() const noexcept { return windows_ >= kWindowsToKnow; }
  double ratio() const noexcept { return sxx_ > 0 ? sxy_ / sxx_ : 0.0; }
  // The ratio has stayed outside the band for kWindowsToWarn windows in a row.
  bool persistently_off() const noexcept { return off_in_a_row_ >= kWindowsToWarn; }

 private:
  void restart(double t, double position) noexcept;

  bool started_ = false;
  double t_last_ = 0, v_last_ = 0;
  double t_start_ = 0, p_start_ = 0;
  double integral_ = 0;  // ∫ velocity dt since the window's start
  double sxy_ = 0, sxx_ = 0;
  int windows_ = 0;
  int off_in_a_row_ = 0;
};

}  // namespace bytewrist::control
