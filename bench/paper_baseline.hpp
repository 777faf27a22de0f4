// The paper's kinematics method (section III), implemented faithfully as the benchmarks' baseline:
// forward kinematics by Newton-Raphson on the three dot-product equations of eq. 4 for phi, the
// rotation from eq. 7-9, the RPY angles from eq. 10, and the numerical Jacobian of eq. 13.
// Only the errata of docs/kinematics.md §7 apply: the platform normal's sign (erratum 1, so that
// the rotation is proper), the forward difference's missing "- alpha(theta)" term (erratum 2), and
// eq. 4's denominator (erratum 4). The Newton step uses the exact derivative of eq. 4 with respect
// to phi (the paper does not say how it forms it; this is the most favourable choice for the
// baseline).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <numbers>

#include "bytewrist/kinematics/geometry.hpp"
#include "bytewrist/kinematics/orientation.hpp"

namespace bytewrist::paper {

struct ForwardResult {
  Eigen::Vector3d rpy;  // eq. 10, yaw in (-pi, pi]
  Eigen::Vector3d phi;
  Eigen::Matrix3d R;
  int iterations = 0;
  bool converged = false;
};

class PaperMethod {
 public:
  static constexpr double kPaperStep = 1e-3;  // the paper's chosen delta theta
  static constexpr int kMaxIterations = 100;
  static constexpr double kTolerance = 1e-12;  // on the residual of eq. 4 and on the step

  explicit PaperMethod(const kinematics::Geometry& g)
      : R2_(g.R2), theta0_(std::atan(g.R1 / g.h)), s0_(std::sin(theta0_)), c0_(std::cos(theta0_)) {}

  // Eq. 2 and 3: O1P_{i+3} for linkage angle theta and arc-link angle phi.
  Eigen::Vector3d platform_point(double theta, double phi) const {
    const double ct = std::cos(theta), st = std::sin(theta);
    const double cp = std::cos(phi), sp = std::sin(phi);
    return {-R2_ * cp * st + R2_ * sp * c0_ * ct, R2_ * cp * ct + R2_ * sp * c0_ * st,
            R2_ * sp * s0_};
  }

  // d(O1P_{i+3}) / d(phi).
  Eigen::Vector3d platform_point_derivative(double theta, double phi) const {
    const double ct = std::cos(theta), st = std::sin(theta);
    const double cp = std::cos(phi), sp = std::sin(phi);
    return {R2_ * sp * st + R2_ * cp * c0_ * ct, -R2_ * sp * ct + R2_ * cp * c0_ * st,
            R2_ * cp * s0_};
  }

  // Newton-Raphson on eq. 4 from phi_start (the paper's natural start is the initial pose, phi =
  // 0).
  ForwardResult forward(const Eigen::Vector3d& theta,
                        const Eigen::Vector3d& phi_start = Eigen::Vector3d::Zero()) const {
    constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    const double target = std::cos(2.0 * std::numbers::pi / 3.0);
    ForwardResult result;
    Eigen::Vector3d phi = phi_start;
    for (int k = 0; k < kMaxIterations; ++k) {
      Eigen::Vector3d p[3], dp[3];
      for (int i = 0; i < 3; ++i) {
        p[i] = platform_point(theta[i], phi[i]);
        dp[i] = platform_point_derivative(theta[i], phi[i]);
      }
      Eigen::Vector3d g;
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) {
        const int i = kPairs[r][0], j = kPairs[r][1];
        const double norms = p[i].norm() * p[j].norm();
        g[r] = p[i].dot(p[j]) / norms - target;
        // |p| is constant in phi (dp is orthogonal to p), so only the dot product varies.
        J(r, i) = dp[i].dot(p[j]) / norms;
        J(r, j) = p[i].dot(dp[j]) / norms;
      }
      if (g.cwiseAbs().maxCoeff() < kTolerance) {
        result.converged = true;
        break;
      }
      const Eigen::Vector3d step = J.completeOrthogonalDecomposition().solve(-g);
      if (!step.allFinite()) break;
      phi += step;
      result.iterations = k + 1;
      if (step.cwiseAbs().maxCoeff() < kTolerance) {
        result.converged = true;
        break;
      }
    }
    result.phi = phi;
    result.R = rotation(theta, phi);
    result.rpy = kinematics::rpy_from_rotation(result.R);
    return result;
  }

  // Eq. 7-9: the second column from P4, the first from P5, the third from the platform normal of
  // eq. 6 (negated: erratum 1).
  Eigen::Matrix3d rotation(const Eigen::Vector3d& theta, const Eigen::Vector3d& phi) const {
    const Eigen::Vector3d p4 = platform_point(theta[0], phi[0]);
    const Eigen::Vector3d p5 = platform_point(theta[1], phi[1]);
    const Eigen::Vector3d p6 = platform_point(theta[2], phi[2]);
    const double a = 4.0 * std::numbers::pi / 3.0;
    Eigen::Matrix3d R;
    R.col(1) = p4 / R2_;
    R.col(0) = (p5 / R2_ - std::cos(a) * R.col(1)) / -std::sin(a);
    const Eigen::Vector3d n = (p5 - p4).cross(p6 - p4);
    R.col(2) = -n / n.norm();
    return R;
  }

  // Eq. 12-13 with erratum 2: forward differences of FK with step delta, rows in rpy order
  // (d roll, d pitch, d yaw) to compare with d(rpy)/d(theta). Three extra FK solves, each started
  // from the base solution's phi.
  Eigen::Matrix3d numerical_jacobian(const Eigen::Vector3d& theta,
                                     double delta = kPaperStep) const {
    const ForwardResult base = forward(theta);
    Eigen::Matrix3d J;
    for (int j = 0; j < 3; ++j) {
      const ForwardResult moved = forward(theta + Eigen::Vector3d::Unit(j) * delta, base.phi);
      J.col(j) = (moved.rpy - base.rpy) / delta;
    }
    return J;
  }

 private:
  double R2_, theta0_, s0_, c0_;
};

}  // namespace bytewrist::paper
