// Kinematics of the ByteWrist spherical 3-RRR mechanism with coaxial inputs (docs/kinematics.md):
// closed-form inverse kinematics, forward kinematics by Newton on SO(3), and the analytic
// Jacobians. Pure and real-time safe: no I/O, no clocks, no logging, no heap allocation; every
// failure is a KinematicsError, never a NaN.
//
// Conventions: rpy = [roll, pitch, yaw] with R = Rz(yaw) Ry(pitch) Rx(roll); theta = the three
// driving-linkage angles about z, home = [0, 4pi/3, 2pi/3]; phi = the arc links' rotations about
// their middle joint axes (0 at home). Yaw is multi-turn: theta and yaw are never wrapped to
// (-pi, pi] but unwrapped next to a reference, so crossing +-pi never spins a linkage by 2pi.
#pragma once

#include <Eigen/Core>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/kinematics/errors.hpp"
#include "bytewrist/kinematics/geometry.hpp"
#include "bytewrist/kinematics/geometry_validation.hpp"

namespace bytewrist::kinematics {

// The home pose's driving-linkage angles [0, 4pi/3, 2pi/3].
Eigen::Vector3d home_theta() noexcept;

struct IkSolution {
  Eigen::Vector3d theta;  // driving-linkage angles, each unwrapped near its reference
  Eigen::Vector3d phi;    // arc-link angles, home branch (cos phi > 0)
};

struct FkSolution {
  Eigen::Vector3d rpy;  // yaw unwrapped near the reference yaw (multi-turn)
  Eigen::Matrix3d R;    // platform orientation, a proper rotation
  Eigen::Vector3d phi;  // arc-link angles, home branch
  // Distance to a parallel singularity: 1 / cond2(A), A's rows (a_i x v_i)^T; in (0, 1], ~1 at
  // home,
  // >= 0.55 over the workspace with Table 1's geometry, -> 0 at a singularity.
  double conditioning = 0.0;
  int iterations = 0;  // Newton steps taken
};

class Kinematics {
 public:
  // Validates the geometry (eq. 1) first.
  static Expected<Kinematics, GeometryError> create(const Geometry& geometry,
                                                    double tolerance = kDefaultGeometryTolerance);

  const Geometry& geometry() const noexcept { return geometry_; }
  double theta0() const noexcept { return theta0_; }  // atan(R1 / h)

  // Closed-form IK. Each theta_i is unwrapped to the 2pi-turn nearest theta_ref_i (pass the current
  // or previous theta); without a reference, home_theta() + yaw.
  Expected<IkSolution, KinematicsError> inverse(const Eigen::Vector3d& rpy) const noexcept;
  Expected<IkSolution, KinematicsError> inverse(const Eigen::Vector3d& rpy,
                                                const Eigen::Vector3d& theta_ref) const noexcept;
  // The same from a rotation matrix (must be a proper rotation).
  Expected<IkSolution, KinematicsError> inverse_rotation(
      const Eigen::Matrix3d& R, const Eigen::Vector3d& theta_ref) const noexcept;

  // FK by Newton on SO(3). Cold start from Rz(mean(theta - home)), yaw unwrapped near that mean;
  // warm start from a previous solution's R, yaw unwrapped near its yaw.
  Expected<FkSolution, KinematicsError> forward(const Eigen::Vector3d& theta) const noexcept;
  Expected<FkSolution, KinematicsError> forward(const Eigen::Vector3d& theta,
                                                const FkSolution& previous) const noexcept;

  // The Jacobians at a solved pose (theta and its R, e.g. from forward() or from inverse() with
  // rotation_from_rpy()). omega = omega_jacobian * theta_dot (base-frame angular velocity);
  // rpy_dot = rpy_rate_jacobian * theta_dot.
  Expected<Eigen::Matrix3d, KinematicsError> omega_jacobian(
      const Eigen::Vector3d& theta, const Eigen::Matrix3d& R) const noexcept;
  Expected<Eigen::Matrix3d, KinematicsError> rpy_rate_jacobian(
      const Eigen::Vector3d& theta, const Eigen::Matrix3d& R) const noexcept;

  // Inverse velocity maps for feed-forward: theta_dot = B^-1 A omega, and the same from rpy rates.
  Expected<Eigen::Vector3d, KinematicsError> theta_rate_from_omega(
      const Eigen::Vector3d& theta, const Eigen::Matrix3d& R,
      const Eigen::Vector3d& omega) const noexcept;
  Expected<Eigen::Vector3d, KinematicsError> theta_rate_from_rpy_rate(
      const Eigen::Vector3d& theta, const Eigen::Matrix3d& R,
      const Eigen::Vector3d& rpy_rate) const noexcept;

  // 1 / cond2(A) at a pose (see FkSolution::conditioning); 0 for non-finite input.
  double conditioning(const Eigen::Vector3d& theta, const Eigen::Matrix3d& R) const noexcept;

 private:
  explicit Kinematics(const Geometry& geometry) noexcept;

  Geometry geometry_;
  double theta0_ = 0.0;
  double sin0_ = 0.0;
  double cos0_ = 0.0;
};

}  // namespace bytewrist::kinematics
