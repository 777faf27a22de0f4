// The following-error rule, pure: a motor whose measured position stays further from its command
// than a window for longer than a time is not following (a jammed linkage, a drive another tool
// put in another mode, a second program commanding it), whatever the daemon commands. Only motors
// under a position command (kp > 0) are judged: damping and stop frames command no position.
#pragma once

#include <array>
#include <chrono>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/control/fault_policy.hpp"

namespace bytewrist::control {

struct FollowingLimits {
  double window = 0.0;               // rad, motor side
  std::chrono::nanoseconds time{0};  // out of the window for longer than this latches
};

class FollowingWatch {
 public:
  // One cycle's judgement: the fault (following_error, the motor, its error in mrad as the bits)
  // once a motor has been out of the window for longer than the time.
  std::optional<FaultReason> check(const MotorObservations& motors, const FollowingLimits& limits,
                                   MonotonicTime now) noexcept;
  // Nothing is being followed (not enabled): no motor is out of its window.
  void reset() noexcept { out_since_ = {}; }

 private:
  std::array<std::optional<MonotonicTime>, 3> out_since_{};
};

}  // namespace bytewrist::control
