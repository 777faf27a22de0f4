// Orientation conventions shared by the kinematics, the controller and the CLI:
// rpy = [roll, pitch, yaw], R = Rz(yaw) * Ry(pitch) * Rx(roll) (eq. 5), extraction by eq. 10.
#pragma once

#include <Eigen/Core>

namespace bytewrist::kinematics {

// R = Rz(rpy[2]) * Ry(rpy[1]) * Rx(rpy[0]).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) noexcept;

// Eq. 10; yaw in (-pi, pi]. Use unwrap_near() to make it multi-turn.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) noexcept;

// The angle equal to `angle` modulo 2*pi that is nearest to `reference`.
double unwrap_near(double angle, double reference) noexcept;

// Maps rpy rates to the angular velocity (base frame): omega = E(rpy) * rpy_rate.
// E = [[cy*cp, -sy, 0], [sy*cp, cy, 0], [-sp, 0, 1]]; singular only at cos(pitch) = 0.
Eigen::Matrix3d omega_from_rpy_rate_matrix(const Eigen::Vector3d& rpy) noexcept;

}  // namespace bytewrist::kinematics
