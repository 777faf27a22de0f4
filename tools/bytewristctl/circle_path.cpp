#include "circle_path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bytewrist::ctl {

std::array<double, 3> CirclePath::at(double t) const {
  const auto circle = [this](double s) -> std::array<double, 3> {
    const double phase = 2.0 * std::numbers::pi * s / period;
    return {radius * std::cos(phase), radius * std::sin(phase), 0.0};
  };
  const std::array<double, 3> on_circle = circle(t - approach);
  if (!(approach > 0) || t >= approach) return on_circle;
  const double s = std::clamp(t / approach, 0.0, 1.0);
  const double w = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  return {start[0] + w * (on_circle[0] - start[0]), start[1] + w * (on_circle[1] - start[1]),
          start[2] + w * (on_circle[2] - start[2])};
}

std::vector<TimedPose> sample(const CirclePath& path, std::int64_t period_ns) {
  // Compared in whole nanoseconds: 60 ticks of 10 ms are 0.6 s, though 60 * 0.01 is above 0.6.
  const std::int64_t duration_ns = std::llround(path.duration() * 1e9);
  std::vector<TimedPose> points;
  for (std::int64_t k = 0; k * period_ns <= duration_ns; ++k) {
    const double t = static_cast<double>(k * period_ns) * 1e-9;
    points.push_back({t, path.at(t)});
  }
  return points;
}

}  // namespace bytewrist::ctl
