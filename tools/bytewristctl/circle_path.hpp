// The path of `bytewristctl circle`, the paper's motion-range test: an approach from the current
// pose, then roll = R cos(2 pi t / T), pitch = R sin(2 pi t / T), yaw = 0 for the given cycles.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "bytewrist/base/timed_pose.hpp"

namespace bytewrist::ctl {

struct CirclePath {
  double radius = 0.68;  // rad
  double period = 4.0;   // s per revolution
  int cycles = 1;
  double approach = 2.0;  // s from `start` onto the circle (0: none)
  std::array<double, 3> start{};

  double duration() const { return approach + cycles * period; }

  // The pose at t s from the start. During the approach it blends from `start` into the circle
  // running `approach` s early, p = (1 - w) start + w circle(t - approach), with a quintic
  // smoothstep w (w' = w'' = 0 at both ends): it leaves `start` at rest and arrives on the
  // circle's first point with the circle's own velocity and acceleration. Convex combinations of
  // the start and circle points: the tilt never exceeds the larger of the two.
  std::array<double, 3> at(double t) const;
};

// The path's poses every `period_ns` from t = 0 while t <= duration(): the setpoints the stream
// mode sends and the points of the trajectory mode alike.
std::vector<TimedPose> sample(const CirclePath& path, std::int64_t period_ns);

}  // namespace bytewrist::ctl
