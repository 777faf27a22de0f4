#include "bytewrist/control/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bytewrist/control/shaping.hpp"

namespace bytewrist::control {

namespace {

constexpr double kTurn = 2.0 * std::numbers::pi;

// The cubic Hermite segment from (p0, v0) to (p1, v1) over h seconds.
std::array<double, 4> hermite(double p0, double v0, double p1, double v1, double h) noexcept {
  const double slope = (p1 - p0) / h;
  return {p0, v0, (3.0 * slope - 2.0 * v0 - v1) / h, (v0 + v1 - 2.0 * slope) / (h * h)};
}

// The quintic that takes a difference with value p, rate v and acceleration a to 0 (value, rate
// and acceleration) over h seconds.
std::array<double, 6> blend_out(double p, double v, double a, double h) noexcept {
  const double h2 = h * h;
  return {p,
          v,
          a / 2.0,
          (-20.0 * p - 12.0 * v * h - 3.0 * a * h2) / (2.0 * h2 * h),
          (30.0 * p + 16.0 * v * h + 3.0 * a * h2) / (2.0 * h2 * h2),
          (-12.0 * p - 6.0 * v * h - a * h2) / (2.0 * h2 * h2 * h)};
}

// The largest |jerk| of a blend over its span: its jerk is a parabola in s.
double peak_jerk(const std::array<double, 6>& c, double h) noexcept {
  const auto jerk = [&](double s) { return 6.0 * c[3] + s * (24.0 * c[4] + s * 60.0 * c[5]); };
  double peak = std::max(std::abs(jerk(0.0)), std::abs(jerk(h)));
  if (c[5] != 0.0) {
    const double vertex = -24.0 * c[4] / (120.0 * c[5]);
    if (vertex > 0.0 && vertex < h) peak = std::max(peak, std::abs(jerk(vertex)));
  }
  return peak;
}

}  // namespace

std::string TrajectoryError::message() const {
  static constexpr const char* kAxes[] = {"roll", "pitch", "yaw"};
  const std::string at = "points[" + std::to_string(point) + "]";
  switch (code) {
    case TrajectoryErrc::kNoPoints:
      return "points must hold at least one point";
    case TrajectoryErrc::kTooManyPoints:
      return "points holds more than " + std::to_string(kMaxTrajectoryPoints) + " points";
    case TrajectoryErrc::kBadStart:
      return "t0 must be a number of CLOCK_MONOTONIC seconds in [0, 1e9]";
    case TrajectoryErrc::kBadTime:
      if (point == 0) return at + ".t must be a finite number >= 0, with t0 + t at most 1e9";
      return at + ".t must be a finite number greater than points[" + std::to_string(point - 1) +
             "].t, with t0 + t at most 1e9";
    case TrajectoryErrc::kBadPose:
      return at + ".rpy: " + (axis >= 0 && axis < 3 ? kAxes[axis] : "a value") +
             " is not a finite number";
  }
  return "bad trajectory";
}

Status<TrajectoryError> Trajectory::build(std::span<const TimedPose> points, double t0,
                                          const kinematics::Workspace& workspace,
                                          std::uint64_t order) noexcept {
  knots_ = 0;
  if (points.empty()) return unexpected(TrajectoryError{TrajectoryErrc::kNoPoints});
  if (points.size() > kMaxTrajectoryPoints) {
    return unexpected(TrajectoryError{TrajectoryErrc::kTooManyPoints});
  }
  if (!(t0 >= 0.0 && t0 <= kMaxTrajectoryTime)) {
    return unexpected(TrajectoryError{TrajectoryErrc::kBadStart});
  }
  bool clamped = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TimedPose& p = points[i];
    const bool in_order = i == 0 ? p.t >= 0.0 : p.t > points[i - 1].t;
    if (!std::isfinite(p.t) || !in_order || !(t0 + p.t <= kMaxTrajectoryTime)) {
      return unexpected(TrajectoryError{TrajectoryErrc::kBadTime, i});
    }
    const auto inside = clamp_setpoint(workspace, Eigen::Vector3d(p.rpy[0], p.rpy[1], p.rpy[2]));
    if (!inside) {
      return unexpected(TrajectoryError{TrajectoryErrc::kBadPose, i, inside.error().axis});
    }
    clamped = clamped || inside->clamped;
    Eigen::Vector3d pose = inside->rpy;
    // Yaw is an angle: each point continues its neighbour the short way round.
    if (i > 0) pose[2] = poses_[i][2] + std::remainder(pose[2] - poses_[i][2], kTurn);
    poses_[i + 1] = pose;
    times_[i + 1] = t0 + p.t;
  }
  const std::size_t n = points.size();
  first_ = 1;
  knots_ = n + 1;
  for (int axis = 0; axis < 3; ++axis) fit_axis(axis, n);
  yaw_offset_ = 0.0;
  joined_ = false;
  points_ = n;
  t0_ = t0;
  t_end_ = times_[n];
  clamped_ = clamped;
  order_ = order;
  return Ok{};
}

// The not-a-knot cubic spline through the n knots 1..n of one axis, solved for its slopes (a
// tridiagonal system, Thomas algorithm; cubic_ holds the elimination's working values). Two
// points give the line, three the parabola through them.
void Trajectory::fit_axis(int axis, std::size_t n) noexcept {
  const auto y = [&](std::size_t i) { return poses_[i + 1][axis]; };
  const auto h = [&](std::size_t i) { return times_[i + 2] - times_[i + 1]; };
  const auto delta = [&](std::size_t i) { return (y(i + 1) - y(i)) / h(i); };
  auto slope = [&](std::size_t i) -> double& { return cubic_[i + 1][axis][1]; };
  auto modified_upper = [&](std::size_t i) -> double& { return cubic_[i + 1][axis][2]; };

  if (n == 1) {
    slope(0) = 0.0;
  } else if (n == 2) {
    slope(0) = slope(1) = delta(0);
  } else if (n == 3) {
    const double h0 = h(0), h1 = h(1), d0 = delta(0), d1 = delta(1);
    const double curvature = (d1 - d0) / (h0 + h1);  // the parabola's half second derivative
    slope(0) = d0 - curvature * h0;
    slope(1) = d0 + curvature * h0;
    slope(2) = d1 + curvature * h1;
  } else {
    // Row i: lower·k[i-1] + diagonal·k[i] + upper·k[i+1] = rhs.
    const auto row = [&](std::size_t i, double& lower, double& diagonal, double& upper,
                         double& rhs) {
      if (i == 0) {
        const double span = h(0) + h(1);
        lower = 0.0;
        diagonal = h(1);
        upper = span;
        rhs = ((h(0) + 2.0 * span) * h(1) * delta(0) + h(0) * h(0) * delta(1)) / span;
      } else if (i == n - 1) {
        const double span = h(n - 3) + h(n - 2);
        lower = span;
        diagonal = h(n - 3);
        upper = 0.0;
        rhs = (h(n - 2) * h(n - 2) * delta(n - 3) +
               (2.0 * span + h(n - 2)) * h(n - 3) * delta(n - 2)) /
              span;
      } else {
        lower = h(i);
        diagonal = 2.0 * (h(i - 1) + h(i));
        upper = h(i - 1);
        rhs = 3.0 * (h(i) * delta(i - 1) + h(i - 1) * delta(i));
      }
    };
    for (std::size_t i = 0; i < n; ++i) {
      double lower, diagonal, upper, rhs;
      row(i, lower, diagonal, upper, rhs);
      if (i > 0) {
        diagonal -= lower * modified_upper(i - 1);
        rhs -= lower * slope(i - 1);
      }
      modified_upper(i) = upper / diagonal;
      slope(i) = rhs / diagonal;
    }
    for (std::size_t i = n - 1; i-- > 0;) slope(i) -= modified_upper(i) * slope(i + 1);
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    cubic_[i + 1][axis] = hermite(y(i), slope(i), y(i + 1), slope(i + 1), h(i));
  }
  cubic_[n][axis] = {y(n - 1), 0.0, 0.0, 0.0};  // after the last point: hold it
}

TrajectorySample Trajectory::evaluate(std::size_t k, double s) const noexcept {
  TrajectorySample out;
  for (int axis = 0; axis < 3; ++axis) {
    const Cubic& c = cubic_[k][axis];
    out.rpy[axis] = c[0] + s * (c[1] + s * (c[2] + s * c[3]));
    out.rate[axis] = c[1] + s * (2.0 * c[2] + s * 3.0 * c[3]);
    out.acceleration[axis] = 2.0 * c[2] + s * 6.0 * c[3];
  }
  out.rpy[2] += yaw_offset_;
  return out;
}

TrajectorySample Trajectory::path(double t) const noexcept {
  const std::size_t last = knots_ - 1;
  if (t >= times_[last]) return evaluate(last, 0.0);
  // The knot at or before `t` (the first one before it).
  const auto* after = std::upper_bound(&times_[first_], &times_[last], t);
  const std::size_t k = std::max(first_, static_cast<std::size_t>(after - &times_[0]) - 1);
  return evaluate(k, t - times_[k]);
}

std::optional<TrajectorySample> Trajectory::sample(MonotonicTime t) const noexcept {
  if (empty()) return std::nullopt;
  const double now = to_seconds(t);
  // Before its start nothing (the caller holds); once joined, the join continued backwards (a
  // cycle that woke early): it starts on the reference it took over from.
  if (!joined_ && now < times_[first_]) return std::nullopt;
  TrajectorySample out = path(now);
  if (!joined_ || now >= join_end_) return out;
  const double s = now - join_start_;
  for (int axis = 0; axis < 3; ++axis) {
    const Quintic& c = join_[axis];
    out.rpy[axis] += c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    out.rate[axis] +=
        c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
    out.acceleration[axis] += 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
  }
  return out;
}

void Trajectory::join_from(MonotonicTime t, const TrajectorySample& from) noexcept {
  if (empty()) return;
  const double now = to_seconds(t);
  joined_ = false;
  TrajectorySample to = path(now);
  // Continue the yaw being followed: the plan is taken by whole turns onto it.
  const double turns = std::round((from.rpy[2] - to.rpy[2]) / kTurn);
  yaw_offset_ += turns * kTurn;
  to.rpy[2] += turns * kTurn;
  const Eigen::Vector3d p = from.rpy - to.rpy, v = from.rate - to.rate,
                        a = from.acceleration - to.acceleration;
  // The shortest span (from kMinJoinSeconds up, a quarter longer each try) whose blend keeps
  // every axis's jerk within kJoinJerk.
  double h = kMinJoinSeconds;
  for (;; h = std::min(h * 1.25, kMaxJoinSeconds)) {
    double worst = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      join_[axis] = blend_out(p[axis], v[axis], a[axis], h);
      worst = std::max(worst, peak_jerk(join_[axis], h));
    }
    if (worst <= kJoinJerk || h >= kMaxJoinSeconds) break;
  }
  join_start_ = now;
  join_end_ = now + h;
  joined_ = true;
}

}  // namespace bytewrist::control
