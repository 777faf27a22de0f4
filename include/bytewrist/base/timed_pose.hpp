// One point of a trajectory as a client gives it: a time (s, relative to the trajectory's t0) and
// a pose rpy = [roll, pitch, yaw] (rad). Shared by the socket protocol and the control core.
#pragma once

#include <array>
#include <cstddef>

namespace bytewrist {

// The most points one trajectory request carries (the protocol promises at least 2000).
inline constexpr std::size_t kMaxTrajectoryPoints = 2048;

// The latest time a trajectory may name: its t0 and every t0 + t (CLOCK_MONOTONIC seconds, about 31
// years of uptime). Far beyond any real plan; it keeps the times inside what the loop converts to
// integer nanoseconds (which overflows near 9.2e9 s: undefined, and different on x86 and arm64).
inline constexpr double kMaxTrajectoryTime = 1e9;

struct TimedPose {
  double t = 0.0;
  std::array<double, 3> rpy{};
};

}  // namespace bytewrist
