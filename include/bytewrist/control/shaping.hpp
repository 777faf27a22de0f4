// Setpoint conditioning in orientation space, pure (time comes in as dt):
//  - clamp_setpoint(): refuses non-finite setpoints, projects the tilt onto the workspace disk of
//    radius (radius - margin) and says whether it did;
//  - SetpointShaper: a second-order rate and acceleration limiter from the current shaped pose to
//    the target, which may move (a trajectory: its rate comes in too). A target within the limits
//    is followed exactly; one beyond them is chased at the limits, without overshoot, and the
//    shaper says it lags. The limits apply to the Euclidean norm of the rpy-rate vector (not per
//    axis), so towards a resting target the shaped pose moves along the straight line and every
//    axis arrives together. Yaw is an angle: the shaper goes the short way round (the yaw error is
//    wrapped into
//    (-pi, pi]), and the shaped yaw is continuous, multi-turn, never wrapped.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/kinematics/workspace.hpp"

namespace bytewrist::control {

enum class SetpointErrc {
  kNonFinite,  // a NaN or an infinity: refused, never clamped
};

struct SetpointError {
  SetpointErrc code = SetpointErrc::kNonFinite;
  int axis = -1;  // 0 roll, 1 pitch, 2 yaw
  std::string message() const;
};

struct ClampedSetpoint {
  Eigen::Vector3d rpy;   // inside the disk of radius - margin
  bool clamped = false;  // the tilt was projected onto the limit
};

Expected<ClampedSetpoint, SetpointError> clamp_setpoint(const kinematics::Workspace& workspace,
                                                        const Eigen::Vector3d& rpy) noexcept;

// A setpoint's yaw is an orientation: the wrist turns the short way round from `current_yaw` (the
// commanded yaw, multi-turn) to it, and no further than the yaw range. Returns the setpoint with
// that yaw, clamped as clamp_setpoint() does ("clamped" also when the yaw range stopped it).
Expected<ClampedSetpoint, SetpointError> clamp_setpoint_from(const kinematics::Workspace& workspace,
                                                             const Eigen::Vector3d& rpy,
                                                             double current_yaw) noexcept;

struct ShapingLimits {
  double max_velocity = 0.0;      // rad/s, norm of the rpy-rate vector
  double max_acceleration = 0.0;  // rad/s^2, norm of its derivative
  // |yaw| of the shaped pose stays within this: a target the short way round beyond it is
  // approached only up to it (the wrist never unwinds a turn of its own accord).
  double yaw_limit = std::numeric_limits<double>::infinity();
};

class SetpointShaper {
 public:
  explicit SetpointShaper(const ShapingLimits& limits) noexcept : limits_(limits) {}

  // Restarts at `rpy` at rest (on enable: the measured pose, so there is never a jump).
  void reset(const Eigen::Vector3d& rpy) noexcept;

  // Advances by dt (s) towards `target`, which moves at `target_rate` (zero for a setpoint);
  // returns the new shaped pose. A non-positive or non-finite dt leaves the state unchanged.
  const Eigen::Vector3d& step(const Eigen::Vector3d& target, double dt) noexcept {
    return step(target, Eigen::Vector3d::Zero(), dt);
  }
  const Eigen::Vector3d& step(const Eigen::Vector3d& target, const Eigen::Vector3d& target_rate,
                              double dt) noexcept;

  // Where the shaped pose comes to rest when braking now at the acceleration limit: the target
  // that "ramp to hold" uses.
  Eigen::Vector3d stopping_pose() const noexcept;

  const Eigen::Vector3d& pose() const noexcept { return pose_; }
  const Eigen::Vector3d& rate() const noexcept { return rate_; }  // rpy rate (rad/s)
  bool at_rest() const noexcept { return rate_.isZero(); }
  // The last step could not follow the target within the limits, and how far it stayed behind
  // (rad; 0 when it followed).
  bool lagging() const noexcept { return lag_ > 0.0; }
  double lag() const noexcept { return lag_; }

 private:
  ShapingLimits limits_;
  Eigen::Vector3d pose_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_ = Eigen::Vector3d::Zero();
  // The pose's own speed over the last step (its difference over dt): the limits bound its change.
  // It is rate_ but while following a moving target exactly (rate_ is then the target's rate, the
  // feed-forward, and the step its motion).
  Eigen::Vector3d step_rate_ = Eigen::Vector3d::Zero();
  double lag_ = 0.0;
};

}  // namespace bytewrist::control
