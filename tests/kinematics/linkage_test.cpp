// The joints' positions: at home exactly where Table 1 puts them, and at any pose each leg's
// segments as long as the geometry says and its arc on the sphere about O1.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bytewrist/kinematics/linkage.hpp"
#include "bytewrist/kinematics/orientation.hpp"
#include "table1.hpp"

namespace bytewrist::kinematics {
namespace {

using test::table1;

TEST(Linkage, HomePutsTheJointsWhereTableOneDoes) {
  const LinkagePose pose = linkage_pose(table1(), home_theta(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(pose.centre, Eigen::Vector3d(0.0, 0.0, 27.35));
  EXPECT_EQ(pose.legs[0].base_joint, Eigen::Vector3d(27.35, 0.0, 0.0));
  EXPECT_EQ(pose.legs[0].platform_joint, Eigen::Vector3d(0.0, 30.0, 27.35));
  for (const LegPose& leg : pose.legs) {
    EXPECT_NEAR(leg.base_joint.norm(), 27.35, 1e-12);
    EXPECT_NEAR(leg.platform_joint.z(), 27.35, 1e-12);  // the platform lies level at home
  }
}

TEST(Linkage, EveryLegKeepsItsLengthsAndItsArcOnTheSphereAboutTheCentre) {
  const Eigen::Vector3d rpy{0.3, -0.4, 1.1};
  const IkSolution ik = *table1().inverse(rpy);
  const LinkagePose pose = linkage_pose(table1(), ik.theta, rotation_from_rpy(rpy));
  const Geometry g;
  for (const LegPose& leg : pose.legs) {
    // The l2 segment within eq. 1's tolerance of Table 1 (38.68 against 38.6787).
    EXPECT_NEAR((leg.base_joint - leg.arc_start).norm(), g.l2, 2e-3);
    EXPECT_NEAR((leg.arc_start - pose.centre).norm(), g.Rl, 1e-12);
    EXPECT_NEAR((leg.arc_end - pose.centre).norm(), g.Rl, 1e-12);
    EXPECT_NEAR((leg.platform_joint - leg.arc_end).norm(), g.l1, 1e-12);
    EXPECT_NEAR(leg.middle_axis.dot(leg.platform_axis), 0.0, 1e-12);  // the arc spans 90°
  }
}

}  // namespace
}  // namespace bytewrist::kinematics
