// Closed-form inverse kinematics and forward kinematics by Newton on SO(3) (docs/kinematics.md
// §4, §5).
#include "bytewrist/kinematics/kinematics.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "bytewrist/kinematics/orientation.hpp"
#include "legs.hpp"

namespace bytewrist::kinematics {
namespace {

// Newton stops when a step is this small: with quadratic convergence the error left is ~1e-20.
constexpr double kStepTolerance = 1e-10;
// A solution must satisfy a_i . v_i = 0 to this (dot product of unit vectors).
constexpr double kResidualTolerance = 1e-12;
// |det| of the Newton matrix (unit rows) below which the step is meaningless.
constexpr double kSingularDeterminant = 1e-9;
constexpr int kMaxIterations = 20;

bool finite(const Eigen::Vector3d& v) noexcept {
  return v.allFinite();
}

// A proper rotation nearest-ish to M (through a normalised quaternion), so a warm start that
// accumulated rounding over many cycles does not drift off SO(3).
Eigen::Matrix3d orthonormalised(const Eigen::Matrix3d& M) noexcept {
  return Eigen::Quaterniond(M).normalized().toRotationMatrix();
}

}  // namespace

Eigen::Vector3d home_theta() noexcept {
  return {legs::kHomeTheta[0], legs::kHomeTheta[1], legs::kHomeTheta[2]};
}

double legs::inverse_condition(const Eigen::Matrix3d& M) noexcept {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(M.transpose() * M, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d lambda = solver.eigenvalues();  // ascending
  if (!(lambda[2] > 0.0)) return 0.0;
  return std::sqrt(std::max(lambda[0], 0.0) / lambda[2]);
}

Expected<Kinematics, GeometryError> Kinematics::create(const Geometry& geometry, double tolerance) {
  if (auto ok = validate_geometry(geometry, tolerance); !ok) return unexpected(ok.error());
  return Kinematics(geometry);
}

Kinematics::Kinematics(const Geometry& geometry) noexcept
    : geometry_(geometry),
      theta0_(std::atan(geometry.R1 / geometry.h)),
      sin0_(std::sin(theta0_)),
      cos0_(std::cos(theta0_)) {}

Expected<IkSolution, KinematicsError> Kinematics::inverse(
    const Eigen::Vector3d& rpy) const noexcept {
  if (!finite(rpy)) return unexpected(KinematicsError{KinematicsErrc::kNonFiniteInput});
  return inverse_rotation(rotation_from_rpy(rpy), home_theta() + Eigen::Vector3d::Constant(rpy[2]));
}

Expected<IkSolution, KinematicsError> Kinematics::inverse(
    const Eigen::Vector3d& rpy, const Eigen::Vector3d& theta_ref) const noexcept {
  if (!finite(rpy)) return unexpected(KinematicsError{KinematicsErrc::kNonFiniteInput});
  return inverse_rotation(rotation_from_rpy(rpy), theta_ref);
}

Expected<IkSolution, KinematicsError> Kinematics::inverse_rotation(
    const Eigen::Matrix3d& R, const Eigen::Vector3d& theta_ref) const noexcept {
  if (!R.allFinite() || !finite(theta_ref)) {
    return unexpected(KinematicsError{KinematicsErrc::kNonFiniteInput});
  }
  IkSolution solution;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = R * legs::home_platform_direction(i);
    const double sin_phi = v.z() / sin0_;
    if (!(std::abs(sin_phi) <= 1.0)) {
      return unexpected(KinematicsError{KinematicsErrc::kUnreachable, i, std::abs(sin_phi)});
    }
    const double cos_phi = std::sqrt(std::max(0.0, 1.0 - sin_phi * sin_phi));  // home branch
    // (v.x, v.y) is (sin_phi cos0, cos_phi) turned by theta_i.
    const double theta = std::atan2(v.y(), v.x()) - std::atan2(cos_phi, sin_phi * cos0_);
    solution.theta[i] = unwrap_near(theta, theta_ref[i]);
    solution.phi[i] = std::atan2(sin_phi, cos_phi);
  }
  return solution;
}

Expected<FkSolution, KinematicsError> Kinematics::forward(
    const Eigen::Vector3d& theta) const noexcept {
  if (!finite(theta)) return unexpected(KinematicsError{KinematicsErrc::kNonFiniteInput});
  FkSolution start;
  const double yaw_estimate = (theta - home_theta()).mean();
  start.R = Eigen::AngleAxisd(yaw_estimate, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  start.rpy = {0.0, 0.0, yaw_estimate};
  return forward(theta, start);
}

Expected<FkSolution, KinematicsError> Kinematics::forward(
    const Eigen::Vector3d& theta, const FkSolution& previous) const noexcept {
  if (!finite(theta) || !previous.R.allFinite() || !std::isfinite(previous.rpy[2])) {
    return unexpected(KinematicsError{KinematicsErrc::kNonFiniteInput});
  }
  Eigen::Matrix3d R = orthonormalised(previous.R);
  Eigen::Vector3d cos_theta, sin_theta, v0[3], a[3];
  for (int i = 0; i < 3; ++i) {
    cos_theta[i] = std::cos(theta[i]);
    sin_theta[i] = std::sin(theta[i]);
    v0[i] = legs::home_platform_direction(i);
    a[i] = {sin0_ * cos_theta[i], sin0_ * sin_theta[i], -cos0_};
  }

  // Residuals f_i = a_i . (R v_i0); under R <- exp([d]x) R they change by (R v_i0 x a_i) . d.
  Eigen::Matrix3d J;
  Eigen::Vector3d f;
  const auto evaluate = [&] {
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d v = R * v0[i];
      // Written out so that the home pose gives exactly 0 (the products cancel bit for bit).
      f[i] = sin0_ * (cos_theta[i] * v.x() + sin_theta[i] * v.y()) - cos0_ * v.z();
      J.row(i) = v.cross(a[i]).transpose();
    }
  };

  FkSolution solution;
  bool converged = false;
  evaluate();
  for (int k = 0; k < kMaxIterations && !converged; ++k) {
    if (f.cwiseAbs().maxCoeff() == 0.0) {
      converged = true;
      break;
    }
    const double det = J.determinant();
    if (!(std::abs(det) >= kSingularDeterminant)) {
      return unexpected(KinematicsError{KinematicsErrc::kSingular, -1, std::abs(det)});
    }
    const Eigen::Vector3d step = -(J.inverse() * f);
    const double angle = step.norm();
    if (!std::isfinite(angle)) {
      return unexpected(KinematicsError{KinematicsErrc::kNotConverged, -1, angle});
    }
    if (angle > 0.0) R = Eigen::AngleAxisd(angle, step / angle).toRotationMatrix() * R;
    solution.iterations = k + 1;
    converged = angle <= kStepTolerance;
    evaluate();
  }
  Eigen::Index worst = 0;
  const double residual = f.cwiseAbs().maxCoeff(&worst);
  if (!converged || !(residual <= kResidualTolerance)) {
    return unexpected(
        KinematicsError{KinematicsErrc::kNotConverged, static_cast<int>(worst), residual});
  }

  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = R * v0[i];
    const Eigen::Vector3d u{-sin_theta[i], cos_theta[i], 0.0};
    const Eigen::Vector3d w{cos0_ * cos_theta[i], cos0_ * sin_theta[i], sin0_};
    const double cos_phi = v.dot(u);
    if (!(cos_phi > 0.0)) {
      return unexpected(KinematicsError{KinematicsErrc::kOffHomeBranch, i, cos_phi});
    }
    solution.phi[i] = std::atan2(v.dot(w), cos_phi);
  }
  solution.R = R;
  solution.rpy = rpy_from_rotation(R);
  solution.rpy[2] = unwrap_near(solution.rpy[2], previous.rpy[2]);
  solution.conditioning = legs::inverse_condition(J);
  return solution;
}

}  // namespace bytewrist::kinematics
