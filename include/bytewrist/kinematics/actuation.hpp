// The actuation mapping between driving-linkage angles (theta) and motor positions, kept explicit
// and out of the kinematics (docs/kinematics.md §3, "the three stages are nested"):
//   motor = offset + dir .* (M * (theta - theta_home))        (positions)
//   motor_velocity = dir .* (M * theta_dot)                    (velocities, no offset)
//   tau_theta = M^T * (dir .* tau_motor)                       (torques, by virtual work)
// Default M is the nested drive train: q1 = dt1, q2 = dt2 - dt1, q3 = dt3 - dt2.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::kinematics {

using ActuationMatrix = std::array<std::array<double, 3>, 3>;  // row i = motor (stage) i

inline constexpr ActuationMatrix kNestedActuation{{{1, 0, 0}, {-1, 1, 0}, {0, -1, 1}}};

enum class ActuationErrc {
  kNonFinite,      // a NaN or an infinity in the matrix, the offsets or the home angles
  kNotInvertible,  // the matrix is (numerically) singular
  kBadDirection,   // a direction other than +1 or -1
};

struct ActuationError {
  ActuationErrc code = ActuationErrc::kNonFinite;
  int motor = -1;  // 0..2 for kBadDirection / a non-finite offset, else -1
  std::string message() const;
};

class ActuationMap {
 public:
  // theta_home defaults to home_theta(); directions are +1/-1; offsets are the motor positions at
  // the home pose (rad).
  static Expected<ActuationMap, ActuationError> create(const ActuationMatrix& matrix,
                                                       const std::array<int, 3>& direction,
                                                       const std::array<double, 3>& zero_offset);
  static Expected<ActuationMap, ActuationError> create(const ActuationMatrix& matrix,
                                                       const std::array<int, 3>& direction,
                                                       const std::array<double, 3>& zero_offset,
                                                       const Eigen::Vector3d& theta_home);
  // Nested stages, directions +1, offsets 0.
  static ActuationMap nested() noexcept;

  Eigen::Vector3d motor_from_theta(const Eigen::Vector3d& theta) const noexcept;
  Eigen::Vector3d theta_from_motor(const Eigen::Vector3d& motor) const noexcept;
  Eigen::Vector3d motor_velocity_from_theta_rate(const Eigen::Vector3d& theta_rate) const noexcept;
  Eigen::Vector3d theta_rate_from_motor_velocity(
      const Eigen::Vector3d& motor_velocity) const noexcept;
  Eigen::Vector3d theta_torque_from_motor_torque(
      const Eigen::Vector3d& motor_torque) const noexcept;
  Eigen::Vector3d motor_torque_from_theta_torque(
      const Eigen::Vector3d& theta_torque) const noexcept;

  const Eigen::Matrix3d& matrix() const noexcept { return m_; }

 private:
  ActuationMap() = default;

  Eigen::Matrix3d m_;
  Eigen::Matrix3d m_inv_;
  Eigen::Vector3d direction_;
  Eigen::Vector3d offset_;
  Eigen::Vector3d theta_home_;
};

}  // namespace bytewrist::kinematics
