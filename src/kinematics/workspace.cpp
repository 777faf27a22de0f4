// The tilt limit of eq. 14 and the projection of setpoints onto it.
#include "bytewrist/kinematics/workspace.hpp"

#include <algorithm>
#include <cmath>

namespace bytewrist::kinematics {

Expected<Workspace, WorkspaceError> Workspace::create(double radius, double margin,
                                                      double yaw_limit) noexcept {
  if (!std::isfinite(radius) || !std::isfinite(margin) || !(radius > 0.0) || !(margin >= 0.0) ||
      !(margin < radius) || !(yaw_limit > 0.0)) {
    return unexpected(WorkspaceError{WorkspaceErrc::kBadLimits});
  }
  return Workspace(radius, margin, yaw_limit);
}

bool Workspace::contains(const Eigen::Vector3d& rpy) const noexcept {
  return rpy.allFinite() && rpy[0] * rpy[0] + rpy[1] * rpy[1] < radius_ * radius_ &&
         std::abs(rpy[2]) <= yaw_limit_;
}

Expected<Eigen::Vector3d, WorkspaceError> Workspace::project(
    const Eigen::Vector3d& rpy) const noexcept {
  if (!rpy.allFinite()) return unexpected(WorkspaceError{WorkspaceErrc::kNonFiniteInput});
  const double clamp = radius_ - margin_;
  const double tilt = std::hypot(rpy[0], rpy[1]);
  const double yaw = std::clamp(rpy[2], -yaw_limit_, yaw_limit_);
  if (tilt <= clamp && contains(rpy)) return rpy;
  if (tilt <= clamp && contains({rpy[0], rpy[1], yaw})) return Eigen::Vector3d(rpy[0], rpy[1], yaw);
  // Scale onto the clamp circle; rounding may leave the result a hair outside a zero-margin limit,
  // so shrink by ulps until it is strictly inside.
  double scale = clamp / tilt;
  Eigen::Vector3d projected{rpy[0] * scale, rpy[1] * scale, yaw};
  while (!contains(projected)) {
    scale = std::nextafter(scale, 0.0);
    projected = {rpy[0] * scale, rpy[1] * scale, yaw};
  }
  return projected;
}

}  // namespace bytewrist::kinematics
