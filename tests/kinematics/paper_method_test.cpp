// Our kinematics held to an implementation written apart from it: the paper's own method
// (bench/paper_baseline.hpp: Newton on eq. 4 for the arc-link angles, the rotation from eq. 7-9),
// over the workspace. Our IK's outputs are solved back to their pose by the paper's FK and closed
// on the geometry (each leg's platform joint, from its linkage and arc-link angle, is where the
// platform's rotation puts that joint); our FK agrees with the paper's on the same angles.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "../../bench/paper_baseline.hpp"
#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/orientation.hpp"

namespace bytewrist::kinematics {
namespace {

// Poses over the workspace: tilt 0 to 0.69 (the limit is 0.7) in 12 directions, 5 yaws.
std::vector<Eigen::Vector3d> workspace_poses() {
  std::vector<Eigen::Vector3d> poses;
  for (const double tilt : {0.0, 0.1, 0.25, 0.4, 0.55, 0.69}) {
    for (int d = 0; d < 12; ++d) {
      const double a = d * std::numbers::pi / 6.0;
      for (const double yaw : {-3.0, -1.5, 0.0, 1.5, 3.0}) {
        poses.emplace_back(tilt * std::cos(a), tilt * std::sin(a), yaw);
      }
    }
  }
  return poses;
}

const Geometry kGeometry{};

TEST(PaperMethod, SolvesEveryIkOutputBackToItsPose) {
  const auto ours = *Kinematics::create(kGeometry, kDefaultGeometryTolerance);
  const paper::PaperMethod paper(kGeometry);
  for (const Eigen::Vector3d& rpy : workspace_poses()) {
    const auto ik = ours.inverse(rpy);
    ASSERT_TRUE(ik) << rpy.transpose();
    // Started from our phi (from phi = 0 the paper's Newton lands on another branch at large yaw):
    // it must stay there, eq. 4 holding, and eq. 7-9 must give the pose.
    const paper::ForwardResult fk = paper.forward(ik->theta, ik->phi);
    ASSERT_TRUE(fk.converged) << rpy.transpose();
    EXPECT_LT((fk.R - rotation_from_rpy(rpy)).norm(), 1e-9) << rpy.transpose();
  }
}

TEST(PaperMethod, AgreesWithOurFkOverTheWorkspace) {
  const auto ours = *Kinematics::create(kGeometry, kDefaultGeometryTolerance);
  const paper::PaperMethod paper(kGeometry);
  for (const Eigen::Vector3d& rpy : workspace_poses()) {
    const Eigen::Vector3d theta = ours.inverse(rpy)->theta;
    const auto fk = ours.forward(theta);
    ASSERT_TRUE(fk) << rpy.transpose();
    const paper::ForwardResult theirs = paper.forward(theta, fk->phi);
    ASSERT_TRUE(theirs.converged);
    EXPECT_LT((rotation_from_rpy(fk->rpy) - theirs.R).norm(), 1e-9) << rpy.transpose();
  }
}

// Closure: leg i's platform joint from its own angles (eq. 2-3) is the platform's joint i where
// the pose's rotation puts it: R2 times the rotated unit vector at 0, 240 and 120 degrees round
// the platform (eq. 7-9: P4 on the platform's y axis, P5 and P6 a third of a turn either way).
TEST(PaperMethod, ClosesEveryLegOfAnIkSolutionOnThePlatform) {
  const auto ours = *Kinematics::create(kGeometry, kDefaultGeometryTolerance);
  const paper::PaperMethod paper(kGeometry);
  const double angles[3] = {0.0, 4.0 * std::numbers::pi / 3.0, 2.0 * std::numbers::pi / 3.0};
  for (const Eigen::Vector3d& rpy : workspace_poses()) {
    const auto ik = ours.inverse(rpy);
    ASSERT_TRUE(ik);
    const Eigen::Matrix3d R = rotation_from_rpy(rpy);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d on_platform =
          kGeometry.R2 * R * Eigen::Vector3d(-std::sin(angles[i]), std::cos(angles[i]), 0.0);
      const Eigen::Vector3d from_leg = paper.platform_point(ik->theta[i], ik->phi[i]);
      EXPECT_LT((from_leg - on_platform).norm(), 1e-9 * kGeometry.R2)
          << "leg " << i + 1 << " at " << rpy.transpose();
      EXPECT_NEAR(from_leg.norm(), kGeometry.R2, 1e-12 * kGeometry.R2);  // on the sphere
    }
  }
}

}  // namespace
}  // namespace bytewrist::kinematics
