#include "bytewrist/control/following_error.hpp"

#include <cmath>

namespace bytewrist::control {

std::optional<FaultReason> FollowingWatch::check(const MotorObservations& motors,
                                                 const FollowingLimits& limits,
                                                 MonotonicTime now) noexcept {
  for (int i = 0; i < 3; ++i) {
    const MotorObservation& m = motors[i];
    const double error = std::abs(m.position - m.command);
    // Not under a position command, or within the window (a NaN is outside it): the clock resets.
    if (!m.commanded || error <= limits.window) {
      out_since_[i].reset();
      continue;
    }
    if (!out_since_[i]) out_since_[i] = now;
    if (now - *out_since_[i] > limits.time) {
      const double mrad =
          std::isfinite(error) ? std::round(std::fmin(error * 1000.0, 4.0e9)) : 4.0e9;
      return FaultReason{FaultKind::following_error, i, static_cast<std::uint32_t>(mrad), now};
    }
  }
  return std::nullopt;
}

}  // namespace bytewrist::control
