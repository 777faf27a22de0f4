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

struct State {
  double p, v, a;  // position, velocity, acceleration
};

// The quintic Hermite segment from `from` to `to` over h seconds: position, velocity and
// acceleration match at both ends.
std::array<double, 6> quintic(State from, State to, double h) noexcept {
  const double d = to.p - from.p, h2 = h * h;
  return {
      from.p,
      from.v,
      from.a / 2.0,
      (20.0 * d - (8.0 * to.v + 12.0 * from.v) * h - (3.0 * from.a - to.a) * h2) / (2.0 * h2 * h),
      (-30.0 * d + (14.0 * to.v + 16.0 * from.v) * h + (3.0 * from.a - 2.0 * to.a) * h2) /
          (2.0 * h2 * h2),
      (12.0 * d - 6.0 * (to.v + from.v) * h - (from.a - to.a) * h2) / (2.0 * h2 * h2 * h)};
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
      return "t0 must be a finite number (CLOCK_MONOTONIC seconds)";
    case TrajectoryErrc::kBadTime:
      if (point == 0) return at + ".t must be a finite number >= 0";
      return at + ".t must be a finite number greater than points[" + std::to_string(point - 1) +
             "].t";
    case TrajectoryErrc::kBadPose:
      return at + ".rpy: " + (axis >= 0 && axis < 3 ? kAxes[axis] : "a value") +
             " is not a finite number";
  }
  return "bad trajectory";
}

MonotonicTime Trajectory::at(double seconds) noexcept {
  return MonotonicTime(
      std::chrono::duration_cast<MonotonicClock::duration>(std::chrono::duration<double>(seconds)));
}

Status<TrajectoryError> Trajectory::build(std::span<const TimedPose> points, double t0,
                                          const kinematics::Workspace& workspace,
                                          std::uint64_t order) noexcept {
  knots_ = 0;
  if (points.empty()) return unexpected(TrajectoryError{TrajectoryErrc::kNoPoints});
  if (points.size() > kMaxTrajectoryPoints) {
    return unexpected(TrajectoryError{TrajectoryErrc::kTooManyPoints});
  }
  if (!std::isfinite(t0)) return unexpected(TrajectoryError{TrajectoryErrc::kBadStart});
  bool clamped = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TimedPose& p = points[i];
    const bool in_order = i == 0 ? p.t >= 0.0 : p.t > points[i - 1].t;
    if (!std::isfinite(p.t) || !in_order || !std::isfinite(t0 + p.t)) {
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
  const bool join = joined_ && k == first_;
  for (int axis = 0; axis < 3; ++axis) {
    Quintic c{};
    if (join) {
      c = join_[axis];
    } else {
      std::copy(cubic_[k][axis].begin(), cubic_[k][axis].end(), c.begin());
    }
    out.rpy[axis] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    out.rate[axis] = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
    out.acceleration[axis] = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
  }
  out.rpy[2] += yaw_offset_;
  return out;
}

std::optional<TrajectorySample> Trajectory::sample(MonotonicTime t) const noexcept {
  if (empty()) return std::nullopt;
  const double now = to_seconds(t);
  if (now < times_[first_]) {
    // Before a join's start (a cycle that woke early) the join is continued backwards: it starts
    // on the reference it took over from, with its pose and rate.
    if (!joined_) return std::nullopt;
    return evaluate(first_, now - times_[first_]);
  }
  const std::size_t last = knots_ - 1;
  if (now >= times_[last]) return evaluate(last, 0.0);
  // The knot at or before `now`.
  const auto* after = std::upper_bound(&times_[first_], &times_[last], now);
  const std::size_t k = static_cast<std::size_t>(after - &times_[0]) - 1;
  return evaluate(k, now - times_[k]);
}

void Trajectory::join_from(MonotonicTime t, const TrajectorySample& from) noexcept {
  if (empty()) return;
  const double now = to_seconds(t);
  const double joined = now + kMinJoinSeconds;
  // The first knot the join reaches.
  std::size_t k = static_cast<std::size_t>(
      std::lower_bound(&times_[first_], &times_[knots_], joined) - &times_[0]);
  if (k == knots_) {
    // Past the last point: join it at rest.
    times_[k] = joined;
    cubic_[k] = cubic_[k - 1];
    for (auto& c : cubic_[k]) c = {c[0], 0.0, 0.0, 0.0};
    ++knots_;
  }
  const std::size_t j = k - 1;  // the join's slot (slot 0 when k is the first point)
  joined_ = false;              // knot k as the plan has it, not as an earlier join does
  TrajectorySample to = evaluate(k, 0.0);
  // Continue the yaw being followed: the plan is taken by whole turns onto it.
  const double turns = std::round((from.rpy[2] - to.rpy[2]) / kTurn);
  yaw_offset_ += turns * kTurn;
  to.rpy[2] += turns * kTurn;
  const double h = times_[k] - now;
  for (int axis = 0; axis < 3; ++axis) {
    const double offset = axis == 2 ? yaw_offset_ : 0.0;
    join_[axis] = quintic({from.rpy[axis] - offset, from.rate[axis], from.acceleration[axis]},
                          {to.rpy[axis] - offset, to.rate[axis], to.acceleration[axis]}, h);
  }
  times_[j] = now;
  first_ = j;
  joined_ = true;
}

}  // namespace bytewrist::control
