// The rule for gains changed at run time (bytewristctl gains, the live view): each motor's kp and
// kd stay within a factor of the configured ones (control.tuning_factor) and within its model's
// range, so that tuning by hand can neither make the wrist limp nor make it far stiffer than the
// commissioned config. Pure: no I/O.
#pragma once

#include <cstdint>
#include <string>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::control {

struct GainBounds {
  double kp_min = 0, kp_max = 0;  // N·m/rad
  double kd_min = 0, kd_max = 0;  // N·m·s/rad
};

// [kp / factor, kp · factor] and [kd / factor, kd · factor], the upper ends cut at the model's
// maxima. `factor` >= 1 (the config's rule); 1 allows the configured gains only.
GainBounds gain_bounds(double kp, double kd, double factor, double model_kp_max,
                       double model_kd_max);

enum class GainsErrc : std::uint8_t { kKpOutside, kKdOutside };

struct GainsError {
  GainsErrc code = GainsErrc::kKpOutside;
  int motor = 0;  // 0..2
  double value = 0, low = 0, high = 0;
  // e.g. "motor 2: kp 50 is outside [10, 40] N·m/rad (control.tuning_factor of the config's)"
  std::string message() const;
};

// Ok when `kp` and `kd` are finite and within the bounds of motor `motor` (0..2).
Status<GainsError> check_gains(const GainBounds& bounds, int motor, double kp, double kd);

}  // namespace bytewrist::control
