// RPY <-> rotation (eq. 5 and eq. 10), angle unwrapping, and the rpy-rate -> omega map.
#include "bytewrist/kinematics/orientation.hpp"

#include <cmath>
#include <numbers>

namespace bytewrist::kinematics {

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) noexcept {
  const double cr = std::cos(rpy[0]), sr = std::sin(rpy[0]);
  const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]);
  const double cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) noexcept {
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {roll, pitch, yaw};
}

double unwrap_near(double angle, double reference) noexcept {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  return angle + kTwoPi * std::nearbyint((reference - angle) / kTwoPi);
}

Eigen::Matrix3d omega_from_rpy_rate_matrix(const Eigen::Vector3d& rpy) noexcept {
  const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]);
  const double cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  Eigen::Matrix3d E;
  E << cy * cp, -sy, 0.0,  //
      sy * cp, cy, 0.0,    //
      -sp, 0.0, 1.0;
  return E;
}

}  // namespace bytewrist::kinematics
