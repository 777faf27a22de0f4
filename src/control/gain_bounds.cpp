#include "bytewrist/control/gain_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bytewrist::control {

GainBounds gain_bounds(double kp, double kd, double factor, double model_kp_max,
                       double model_kd_max) {
  return {kp / factor, std::min(kp * factor, model_kp_max), kd / factor,
          std::min(kd * factor, model_kd_max)};
}

std::string GainsError::message() const {
  const bool kp = code == GainsErrc::kKpOutside;
  char text[200];
  std::snprintf(text, sizeof text,
                "motor %d: %s %g is outside [%g, %g] %s (control.tuning_factor of the configured "
                "gain, within the model's range)",
                motor + 1, kp ? "kp" : "kd", value, low, high, kp ? "N·m/rad" : "N·m·s/rad");
  return text;
}

Status<GainsError> check_gains(const GainBounds& bounds, int motor, double kp, double kd) {
  if (!std::isfinite(kp) || kp < bounds.kp_min || kp > bounds.kp_max) {
    return unexpected(GainsError{GainsErrc::kKpOutside, motor, kp, bounds.kp_min, bounds.kp_max});
  }
  if (!std::isfinite(kd) || kd < bounds.kd_min || kd > bounds.kd_max) {
    return unexpected(GainsError{GainsErrc::kKdOutside, motor, kd, bounds.kd_min, bounds.kd_max});
  }
  return Ok{};
}

}  // namespace bytewrist::control
