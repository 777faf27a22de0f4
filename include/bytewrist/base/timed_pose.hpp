// One point of a trajectory as a client gives it: a time (s, relative to the trajectory's t0) and
// a pose rpy = [roll, pitch, yaw] (rad). Shared by the socket protocol and the control core.
#pragma once

#include <array>
#include <cstddef>

namespace bytewrist {

// The most points one trajectory request carries (the protocol promises at least 2000).
inline constexpr std::size_t kMaxTrajectoryPoints = 2048;

struct TimedPose {
  double t = 0.0;
  std::array<double, 3> rpy{};
};

}  // namespace bytewrist
