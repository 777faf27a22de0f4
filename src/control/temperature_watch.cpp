#include "bytewrist/control/temperature_watch.hpp"

#include <algorithm>
#include <cmath>

namespace bytewrist::control {

namespace {

std::uint32_t tenths(double celsius) noexcept {
  if (!(celsius > 0.0)) return 0;  // a NaN too
  return static_cast<std::uint32_t>(std::min(std::round(celsius * 10.0), 65535.0));
}

FaultReason overheated_reason(int motor, double temperature, double threshold,
                              MonotonicTime now) noexcept {
  return FaultReason{FaultKind::motor_overheated, motor, overheat_bits(temperature, threshold),
                     now};
}

}  // namespace

std::uint32_t overheat_bits(double temperature, double threshold) noexcept {
  return tenths(temperature) | (tenths(threshold) << 16);
}

double overheat_temperature(std::uint32_t bits) noexcept {
  return (bits & 0xFFFFu) / 10.0;
}

double overheat_threshold(std::uint32_t bits) noexcept {
  return (bits >> 16) / 10.0;
}

std::optional<FaultReason> check_hot(const MotorObservations& motors, double fault,
                                     MonotonicTime now) noexcept {
  for (int i = 0; i < 3; ++i) {
    const MotorObservation& m = motors[i];
    if (m.seen && m.temperature >= fault) return overheated_reason(i, m.temperature, fault, now);
  }
  return std::nullopt;
}

void TemperatureWatch::observe(const MotorObservations& motors,
                               const TemperatureLimits& limits) noexcept {
  for (int i = 0; i < 3; ++i) {
    const MotorObservation& m = motors[i];
    if (!m.seen || m.last_feedback == last_reply_[i]) continue;  // no new reply
    last_reply_[i] = m.last_feedback;
    hot_replies_[i] =
        m.temperature >= limits.fault ? std::min(hot_replies_[i] + 1, kHotReplies) : 0;
    if (m.temperature >= limits.warning) {
      warning_[i] = true;
    } else if (m.temperature < limits.warning - kTemperatureHysteresis) {
      warning_[i] = false;
    }
  }
}

std::optional<FaultReason> TemperatureWatch::overheated(const MotorObservations& motors,
                                                        const TemperatureLimits& limits,
                                                        MonotonicTime now) const noexcept {
  for (int i = 0; i < 3; ++i) {
    if (hot_replies_[i] >= kHotReplies) {
      return overheated_reason(i, motors[i].temperature, limits.fault, now);
    }
  }
  return std::nullopt;
}

}  // namespace bytewrist::control
