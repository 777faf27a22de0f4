// The per-leg vectors of the mechanism (docs/kinematics.md §2, "Joint model"), shared by IK, FK and
// the Jacobians. a_i: middle joint axis (unit(P_i - O1)); v_i0: platform joint direction at home.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace bytewrist::kinematics::legs {

inline constexpr double kHomeTheta[3] = {0.0, 4.0 * std::numbers::pi / 3.0,
                                         2.0 * std::numbers::pi / 3.0};

// v_i0 = (-sin theta_i0, cos theta_i0, 0).
inline Eigen::Vector3d home_platform_direction(int i) noexcept {
  return {-std::sin(kHomeTheta[i]), std::cos(kHomeTheta[i]), 0.0};
}

// a_i = (sin0 cos theta, sin0 sin theta, -cos0).
inline Eigen::Vector3d middle_axis(double sin0, double cos0, double theta) noexcept {
  return {sin0 * std::cos(theta), sin0 * std::sin(theta), -cos0};
}

// 1 / cond2 of a 3x3 matrix, from the eigenvalues of M^T M (closed form, no allocation).
double inverse_condition(const Eigen::Matrix3d& M) noexcept;

}  // namespace bytewrist::kinematics::legs
