// The tilt limit of eq. 14 and the projection of setpoints onto it.
#include "bytewrist/kinematics/workspace.hpp"

#include <cmath>

namespace bytewrist::kinematics {

Expected<Workspace, WorkspaceError> Workspace::create(double radius, double margin) noexcept {
  if (!std::isfinite(radius) || !std::isfinite(margin) || !(radius > 0.0) || !(margin >= 0.0) ||
      !(margin < radius)) {
    return unexpected(WorkspaceError{WorkspaceErrc::kBadLimits});
  }
  return Workspace(radius, margin);
}

bool Workspace::contains(const Eigen::Vector3d& rpy) const noexcept {
  return rpy.allFinite() && rpy[0] * rpy[0] + rpy[1] * rpy[1] < radius_ * radius_;
}

Expected<Eigen::Vector3d, WorkspaceError> Workspace::project(
    const Eigen::Vector3d& rpy) const noexcept {
  if (!rpy.allFinite()) return unexpected(WorkspaceError{WorkspaceErrc::kNonFiniteInput});
  const double clamp = radius_ - margin_;
  const double tilt = std::hypot(rpy[0], rpy[1]);
  if (tilt <= clamp && contains(rpy)) return rpy;
  // Scale onto the clamp circle; rounding may leave the result a hair outside a zero-margin limit,
  // so shrink by ulps until it is strictly inside.
  double scale = clamp / tilt;
  Eigen::Vector3d projected{rpy[0] * scale, rpy[1] * scale, rpy[2]};
  while (!contains(projected)) {
    scale = std::nextafter(scale, 0.0);
    projected = {rpy[0] * scale, rpy[1] * scale, rpy[2]};
  }
  return projected;
}

}  // namespace bytewrist::kinematics
