// A trajectory: time-stamped poses turned into a smooth reference, pure (times come in).
//   build()     validates the points (nothing is kept from a refused request), clamps each onto
//               the workspace, unwraps yaw between neighbours, and fits a not-a-knot cubic spline
//               per axis through them: C2, exact on cubic polynomials. Allocation-free: it writes
//               into a plan of fixed capacity that the caller owns (the socket thread builds, the
//               loop follows; neither allocates).
//   join_from() the take-over: the part of the plan that is already due when the loop switches to
//               it is replaced by a quintic Hermite segment from the reference being followed (its
//               pose, rate and acceleration) to the plan's next knot, so position, velocity and
//               acceleration stay continuous wherever a new trajectory takes over, and the jerk
//               stays bounded (docs/trajectories.md).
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

// A join spans at least this long (s): a take-over just before a knot joins the knot after it, so
// that the join never asks for a jump in speed.
inline constexpr double kMinJoinSeconds = 0.01;

// A command this far behind the trajectory (rad) is reported lagging: a late cycle's brief
// catching up (a fraction of a milliradian) is not.
inline constexpr double kLaggingTolerance = 0.005;

enum class TrajectoryErrc : std::uint8_t {
  kNoPoints,       // an empty list
  kTooManyPoints,  // more than kMaxTrajectoryPoints
  kBadStart,       // t0 not finite
  kBadTime,        // a point's t not finite, the first negative, or not strictly increasing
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

  // Replaces what is due at `t` with a join from `from` (the reference followed until now) to the
  // first knot at least kMinJoinSeconds later (or to the last point, at rest).
  void join_from(MonotonicTime t, const TrajectorySample& from) noexcept;

  // The reference at `t`; nothing before the start (once joined: the join continued backwards).
  std::optional<TrajectorySample> sample(MonotonicTime t) const noexcept;

  bool empty() const noexcept { return knots_ == 0; }
  // Valid only when not empty.
  MonotonicTime start() const noexcept { return at(times_[first_]); }
  double t0() const noexcept { return t0_; }
  double t_end() const noexcept { return t_end_; }  // the last point's time (s, as t0)
  std::size_t points() const noexcept { return points_; }
  bool clamped() const noexcept { return clamped_; }
  std::uint64_t order() const noexcept { return order_; }

 private:
  using Cubic = std::array<double, 4>;    // p(s) = c[0] + c[1] s + c[2] s^2 + c[3] s^3
  using Quintic = std::array<double, 6>;  // the join's, likewise to s^5
  // Slot 0 is spare (a join at the very first knot goes there), then one per point, then one for a
  // join that ends after the last point.
  static constexpr std::size_t kSlots = kMaxTrajectoryPoints + 2;

  static MonotonicTime at(double seconds) noexcept;
  // Knot k's cubics at local time s = t - times_[k], and their derivative.
  TrajectorySample evaluate(std::size_t k, double s) const noexcept;
  void fit_axis(int axis, std::size_t n) noexcept;

  // Knot k: its absolute time (s) and, per axis, the cubic from it to the next knot (the last
  // knot's is constant: the hold).
  std::array<double, kSlots> times_{};
  std::array<std::array<Cubic, 3>, kSlots> cubic_{};
  std::array<Eigen::Vector3d, kSlots> poses_{};  // the clamped, unwrapped points (build only)
  std::array<Quintic, 3> join_{};                // once joined: knot first_'s segment, per axis
  std::size_t first_ = 1;                        // the knot in use first (a join moves it)
  std::size_t knots_ = 0;                        // one past the last knot; 0 = empty
  double yaw_offset_ = 0.0;  // whole turns added at a join, to continue the yaw being followed
  bool joined_ = false;
  std::size_t points_ = 0;
  double t0_ = 0.0;
  double t_end_ = 0.0;
  bool clamped_ = false;
  std::uint64_t order_ = 0;
};

}  // namespace bytewrist::control
