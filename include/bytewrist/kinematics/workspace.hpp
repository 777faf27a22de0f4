// The workspace limit (eq. 14): pitch^2 + roll^2 < radius^2, a hard structural limit; yaw is free.
// The controller clamps setpoints onto the disk of radius (radius - margin) with project().
#pragma once

#include <Eigen/Core>
#include <string>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::kinematics {

enum class WorkspaceErrc {
  kBadLimits,       // radius not finite and > 0, or margin not finite and in [0, radius)
  kNonFiniteInput,  // a NaN or an infinity in the pose to project
};

struct WorkspaceError {
  WorkspaceErrc code = WorkspaceErrc::kBadLimits;
  std::string message() const;
};

class Workspace {
 public:
  static Expected<Workspace, WorkspaceError> create(double radius, double margin) noexcept;

  double radius() const noexcept { return radius_; }
  double margin() const noexcept { return margin_; }

  // pitch^2 + roll^2 < radius^2; false for non-finite input.
  bool contains(const Eigen::Vector3d& rpy) const noexcept;

  // The pose itself when its tilt is within radius - margin; else roll and pitch scaled radially
  // onto that circle (yaw kept). The result always satisfies contains().
  Expected<Eigen::Vector3d, WorkspaceError> project(const Eigen::Vector3d& rpy) const noexcept;

 private:
  Workspace(double radius, double margin) noexcept : radius_(radius), margin_(margin) {}

  double radius_;
  double margin_;
};

}  // namespace bytewrist::kinematics
