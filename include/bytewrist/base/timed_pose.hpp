// One point of a trajectory as a client gives it: a time (s, relative to the trajectory's t0) and
// a pose rpy = [roll, pitch, yaw] (rad). Shared by the socket protocol and the control core.
#pragma once

#include <array>

namespace bytewrist {

struct TimedPose {
  double t = 0.0;
  std::array<double, 3> rpy{};
};

}  // namespace bytewrist
