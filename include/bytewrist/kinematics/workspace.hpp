// The workspace limit (eq. 14): pitch^2 + roll^2 < radius^2, a hard structural limit; and the yaw
// range |yaw| <= yaw_limit (the linkages turn freely, but the motors' encodable positions do not).
// The controller clamps setpoints onto the disk of radius (radius - margin) and into the yaw range
// with project().
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::kinematics {

enum class WorkspaceErrc {
  kBadLimits,       // radius not finite and > 0, margin not finite and in [0, radius), or yaw_limit
                    // not > 0
  kNonFiniteInput,  // a NaN or an infinity in the pose to project
};

struct WorkspaceError {
  WorkspaceErrc code = WorkspaceErrc::kBadLimits;
  std::string message() const;
};

class Workspace {
 public:
  static Expected<Workspace, WorkspaceError> create(
      double radius, double margin,
      double yaw_limit = std::numeric_limits<double>::infinity()) noexcept;

  double radius() const noexcept { return radius_; }
  double margin() const noexcept { return margin_; }
  double yaw_limit() const noexcept { return yaw_limit_; }

  // pitch^2 + roll^2 < radius^2 and |yaw| <= yaw_limit; false for non-finite input.
  bool contains(const Eigen::Vector3d& rpy) const noexcept;

  // The pose itself when its tilt is within radius - margin and its yaw within the range; else
  // roll and pitch scaled radially onto that circle, yaw clamped into the range. The result always
  // satisfies contains().
  Expected<Eigen::Vector3d, WorkspaceError> project(const Eigen::Vector3d& rpy) const noexcept;

 private:
  Workspace(double radius, double margin, double yaw_limit) noexcept
      : radius_(radius), margin_(margin), yaw_limit_(yaw_limit) {}

  double radius_;
  double margin_;
  double yaw_limit_;
};

}  // namespace bytewrist::kinematics
