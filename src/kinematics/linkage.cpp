#include "bytewrist/kinematics/linkage.hpp"

#include <cmath>

#include "legs.hpp"

namespace bytewrist::kinematics {

LinkagePose linkage_pose(const Kinematics& kinematics, const Eigen::Vector3d& theta,
                         const Eigen::Matrix3d& R) noexcept {
  const Geometry& g = kinematics.geometry();
  const double sin0 = std::sin(kinematics.theta0());
  const double cos0 = std::cos(kinematics.theta0());
  LinkagePose pose;
  pose.centre = {0.0, 0.0, g.h};
  for (int i = 0; i < 3; ++i) {
    LegPose& leg = pose.legs[static_cast<std::size_t>(i)];
    leg.middle_axis = legs::middle_axis(sin0, cos0, theta[i]);
    leg.platform_axis = R * legs::home_platform_direction(i);
    leg.base_joint = {g.R1 * std::cos(theta[i]), g.R1 * std::sin(theta[i]), 0.0};
    leg.arc_start = pose.centre + g.Rl * leg.middle_axis;
    leg.arc_end = pose.centre + g.Rl * leg.platform_axis;
    leg.platform_joint = pose.centre + g.R2 * leg.platform_axis;
  }
  return pose;
}

}  // namespace bytewrist::kinematics
