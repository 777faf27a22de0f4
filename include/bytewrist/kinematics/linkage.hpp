// Where the mechanism's joints are at a pose (docs/kinematics.md §2, "Joint model"): what a
// drawing of the wrist needs, computed by the same model as the IK and FK. Pure: no I/O, no
// allocation. Base axes, millimetres, O0 at the origin.
#pragma once

#include <Eigen/Core>
#include <array>

#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::kinematics {

// One leg: driving linkage i (from the motor axis to P_i), then the arc link: a straight segment
// of l2 from P_i towards O1, a 90° arc of radius Rl about O1 from direction a_i to v_i, and a
// straight segment of l1 out to the platform joint P_{i+3}.
struct LegPose {
  Eigen::Vector3d base_joint;      // P_i = R1 (cos theta_i, sin theta_i, 0)
  Eigen::Vector3d arc_start;       // O1 + Rl a_i
  Eigen::Vector3d arc_end;         // O1 + Rl v_i
  Eigen::Vector3d platform_joint;  // P_{i+3} = O1 + R2 v_i
  Eigen::Vector3d middle_axis;     // a_i = unit(P_i - O1)
  Eigen::Vector3d platform_axis;   // v_i = R v_i0
};

struct LinkagePose {
  Eigen::Vector3d centre;  // O1 = (0, 0, h), the centre of every revolute axis
  std::array<LegPose, 3> legs;
};

// The joints for the linkage angles theta and the platform orientation R that FK solved from
// them (or IK solved theta for).
LinkagePose linkage_pose(const Kinematics& kinematics, const Eigen::Vector3d& theta,
                         const Eigen::Matrix3d& R) noexcept;

}  // namespace bytewrist::kinematics
