#include "bytewrist/control/velocity_scale.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace bytewrist::control {

std::string_view VelocityScaleError::message() const {
  switch (kind) {
    case VelocityScaleErrorKind::too_few_samples:
      return "too few status replies to fit the velocity scale";
    case VelocityScaleErrorKind::no_motion:
      return "the motor did not move: no velocity scale without motion";
    case VelocityScaleErrorKind::no_reported_velocity:
      return "the position moved but the reported velocity stayed at zero";
  }
  return "velocity scale error";
}

Expected<VelocityScaleFit, VelocityScaleError> velocity_scale_ratio(
    std::span<const MotionSample> samples) {
  if (samples.size() < kMinScaleSamples) {
    return unexpected(VelocityScaleError{VelocityScaleErrorKind::too_few_samples});
  }
  // x: the integral of the reported velocity up to each sample; y: the position.
  std::vector<double> x(samples.size(), 0.0);
  double moved_by_velocity = 0;  // ∫ |velocity| dt
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const MotionSample &a = samples[i - 1], &b = samples[i];
    x[i] = x[i - 1] + 0.5 * (a.velocity + b.velocity) * (b.t - a.t);
    moved_by_velocity += 0.5 * (std::abs(a.velocity) + std::abs(b.velocity)) * (b.t - a.t);
  }
  const auto [low, high] = std::minmax_element(
      samples.begin(), samples.end(),
      [](const MotionSample& a, const MotionSample& b) { return a.position < b.position; });
  const double travel = high->position - low->position;
  if (travel < kMinScaleTravel) {
    return unexpected(VelocityScaleError{VelocityScaleErrorKind::no_motion});
  }
  if (moved_by_velocity < 1e-3 * travel) {
    return unexpected(VelocityScaleError{VelocityScaleErrorKind::no_reported_velocity});
  }
  const double n = static_cast<double>(samples.size());
  double mean_x = 0, mean_y = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    mean_x += x[i] / n;
    mean_y += samples[i].position / n;
  }
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    sxx += (x[i] - mean_x) * (x[i] - mean_x);
    sxy += (x[i] - mean_x) * (samples[i].position - mean_y);
  }
  if (!(sxx > 1e-12 * travel * travel)) {  // a velocity that integrates to no travel
    return unexpected(VelocityScaleError{VelocityScaleErrorKind::no_reported_velocity});
  }
  VelocityScaleFit fit;
  fit.ratio = sxy / sxx;
  fit.travel = travel;
  fit.samples = samples.size();
  double squares = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double e = samples[i].position - mean_y - fit.ratio * (x[i] - mean_x);
    squares += e * e;
  }
  fit.residual = std::sqrt(squares / n);
  return fit;
}

bool velocity_scale_agrees(double ratio) {
  return ratio > 0.9 && ratio < 1.1;
}

void VelocityScaleEstimator::restart(double t, double position) noexcept {
  t_start_ = t;
  p_start_ = position;
  integral_ = 0;
}

void VelocityScaleEstimator::observe(double t, double position, double velocity) noexcept {
  if (!started_ || t - t_last_ > kMaxGap || t < t_last_) {
    started_ = true;
    restart(t, position);
  } else {
    integral_ += 0.5 * (velocity + v_last_) * (t - t_last_);
  }
  t_last_ = t;
  v_last_ = velocity;
  const double travel = position - p_start_;
  if (std::abs(travel) >= kWindowTravel) {
    sxy_ = kForgetting * sxy_ + integral_ * travel;
    sxx_ = kForgetting * sxx_ + integral_ * integral_;
    if (windows_ < kWindowsToKnow) ++windows_;
    const double r = ratio();
    const bool off = !(r < kWarnBand && r > 1.0 / kWarnBand);
    off_in_a_row_ = off ? std::min(off_in_a_row_ + 1, kWindowsToWarn) : 0;
    restart(t, position);
  } else if (t - t_start_ > kMaxWindow) {
    restart(t, position);
  }
}

}  // namespace bytewrist::control
