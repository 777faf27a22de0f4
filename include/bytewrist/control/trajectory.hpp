// A trajectory: time-stamped poses turned into a smooth reference, pure (times come in).
//   build()     validates the points (nothing is kept from a refused request), clamps each onto
//               the workspace, unwraps yaw between neighbours, and fits a not-a-knot cubic spline
//               per axis through them: C2, exact on cubic polynomials. Allocation-free: it writes
//               into a plan of fixed capacity that the caller owns (the socket thread builds, the
//               loop follows; neither allocates).
//   join_from() the take-over: where the loop switches to the plan, the difference between the
//               reference followed so far (its pose, rate and acceleration) and the plan is
//               blended out by a quintic, over as long as it takes to keep its jerk within
//               kJoinJerk (at least kMinJoinSeconds): position, velocity and acceleration stay
//               continuous wherever a new trajectory takes over, and the jerk stays bounded
//               (docs/trajectories.md).
//   sample()    the reference and its rate at a time: before the start, nothing (the caller holds;
//               once joined, the join continued backwards); after the end, the last point at rest.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/time.hpp"
#include "bytewrist/base/timed_pose.hpp"
#include "bytewrist/kinematics/workspace.hpp"

namespace bytewrist::control {

// A join blends the difference out over at least this long (s)...
inline constexpr double kMinJoinSeconds = 0.01;
// ...and long enough that the blend's own jerk stays within this (rad/s³, per axis): a hundredth
// of a radian of disagreement takes about 0.1 s; the acceleration limit's 60 rad/s² would take
// 0.12 s to build up at this jerk.
inline constexpr double kJoinJerk = 500.0;
// However far apart they are, a join lasts at most this long (s).
inline constexpr double kMaxJoinSeconds = 1.0;

// A command this far behind the trajectory (rad) is reported lagging: a late cycle's brief
// catching up (a fraction of a milliradian) is not.
inline constexpr double kLaggingTolerance = 0.005;

enum class TrajectoryErrc : std::uint8_t {
  kNoPoints,       // an empty list
  kTooManyPoints,  // more than kMaxTrajectoryPoints
  kBadStart,       // t0 not finite, or outside [0, kMaxTrajectoryTime]
  kBadTime,        // a point's t not finite, the first negative, not strictly increasing, or
                   // t0 + t beyond kMaxTrajectoryTime
  kBadPose,        // a point's rpy not finite
};

struct TrajectoryError {
  TrajectoryErrc code = TrajectoryErrc::kNoPoints;
  std::size_t point = 0;  // the offending point (kBadTime, kBadPose)
  int axis = -1;          // kBadPose: 0 roll, 1 pitch, 2 yaw
  // e.g. "points[3].t must be greater than points[2].t"
  std::string message() const;
};

struct TrajectorySample {
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();          // d(rpy)/dt
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // d²(rpy)/dt²
};

class Trajectory {
 public:
  // Fits the plan to `points` (t relative to `t0`, seconds on CLOCK_MONOTONIC). On an error the
  // plan is left empty. `order` ranks it among the setpoints and trajectories a client sent.
  Status<TrajectoryError> build(std::span<const TimedPose> points, double t0,
                                const kinematics::Workspace& workspace,
                                std::uint64_t order) noexcept;

  // From `t` on, the plan starts at `from` (the reference followed until now) and blends into its
  // own path (after its last point: its last point, at rest).
  void join_from(MonotonicTime t, const TrajectorySample& from) noexcept;

  // The reference at `t`; nothing before the start (once joined: the join continued backwards).
  std::optional<TrajectorySample> sample(MonotonicTime t) const noexcept;
  // How long the join blends (s; 0 before a join).
  double join_seconds() const noexcept { return joined_ ? join_end_ - join_start_ : 0.0; }

  bool empty() const noexcept { return knots_ == 0; }
  // Valid only when not empty.
  MonotonicTime start() const noexcept { return from_seconds(times_[first_]); }
  double t0() const noexcept { return t0_; }
  double t_end() const noexcept { return t_end_; }  // the last point's time (s, as t0)
  std::size_t points() const noexcept { return points_; }
  bool clamped() const noexcept { return clamped_; }
  std::uint64_t order() const noexcept { return order_; }

 private:
  using Cubic = std::array<double, 4>;    // p(s) = c[0] + c[1] s + c[2] s^2 + c[3] s^3
  using Quintic = std::array<double, 6>;  // the join's blend, likewise to s^5
  // One per point, after slot 0.
  static constexpr std::size_t kSlots = kMaxTrajectoryPoints + 1;

  // Knot k's cubics at local time s = t - times_[k], and their derivatives.
  TrajectorySample evaluate(std::size_t k, double s) const noexcept;
  // The plan's own path at `t` (seconds) with its yaw offset, without the join: before the first
  // knot its first cubic continued backwards, after the last knot the last point.
  TrajectorySample path(double t) const noexcept;
  void fit_axis(int axis, std::size_t n) noexcept;

  // Knot k: its absolute time (s) and, per axis, the cubic from it to the next knot (the last
  // knot's is constant: the hold).
  std::array<double, kSlots> times_{};
  std::array<std::array<Cubic, 3>, kSlots> cubic_{};
  std::array<Eigen::Vector3d, kSlots> poses_{};  // the clamped, unwrapped points (build only)
  std::array<Quintic, 3> join_{};             // once joined: the difference blended out, per axis
  double join_start_ = 0.0, join_end_ = 0.0;  // the blend's span (s)
  std::size_t first_ = 1;                     // the first knot
  std::size_t knots_ = 0;                     // one past the last knot; 0 = empty
  double yaw_offset_ = 0.0;  // whole turns added at a join, to continue the yaw being followed
  bool joined_ = false;
  std::size_t points_ = 0;
  double t0_ = 0.0;
  double t_end_ = 0.0;
  bool clamped_ = false;
  std::uint64_t order_ = 0;
};

}  // namespace bytewrist::control
