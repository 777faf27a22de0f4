// The platform's load reflected onto the three motors: the inertia and the weight of the platform
// with its tool, seen through the mechanism at the motors' positions (docs/demo.md, "The
// platform's load").
//
// In motor coordinates q (the motors' positions, their own sense, after their zero), with R the
// platform's orientation from the forward kinematics and J the motor-rate Jacobian (omega = J
// q_dot, the platform's angular velocity in the base frame: the kinematics' omega Jacobian times
// the actuation map's theta_dot per q_dot):
//   I_world = R I_body R^T                  the platform's inertia about the ball centre
//   M(q)    = diag(rotor inertias) + J^T I_world J
//   tau_g   = J^T (c_world x m g),  c_world = R c_body      (gravity's torque on each motor)
//   U       = -m g . c_world                                 (its potential energy; tau_g = -dU/dq)
//   tau_v   = J^T (I_world J_dot q_dot + omega x I_world omega)  (the velocity-product terms)
//   M q_ddot = tau_drive - friction + tau_g - tau_v
// Neglected: the driving linkages' and arc links' own masses (light printed parts; their inertia is
// lumped into each motor's constant rotor inertia, as without the load) and the nested drive
// train's stage-on-stage coupling of the rotors (a stage's housing rides on the linkage below it:
// its inertia about the common axis is part of that constant). Both are small beside the tool's
// offset mass; the platform, the heaviest moving part, is modelled in full.
//
// Pure and real-time safe like the kinematics: no I/O, no clocks, no logging, no heap allocation;
// a pose the kinematics cannot solve is an error, never a NaN.
#pragma once

#include <Eigen/Core>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::emu {

// The ByteWrist platform with a small gripper: a printed platform of ~0.15 kg and a ~0.25 kg tool
// whose centre of mass sits 3 cm above the ball centre along the platform's z axis.
struct LoadParams {
  double mass = 0.4;                               // kg, platform + tool
  Eigen::Vector3d centre_of_mass{0.0, 0.0, 0.03};  // m, platform frame, from the ball centre
  // kg·m², the principal moments about the ball centre along the platform's axes (x, y include
  // m·0.03² of the offset mass).
  Eigen::Vector3d inertia{6.0e-4, 6.0e-4, 3.0e-4};
  // m/s², base frame: a wrist standing upright. A wrist on an arm's end, horizontal: e.g. (-9.81,
  // 0, 0).
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};

  std::string describe() const;
};

enum class LoadErrc {
  kNonFinite,     // a NaN or an infinity among the parameters
  kNegativeMass,  // mass < 0
  kNotAnInertia,  // a moment < 0, or one larger than the other two together
};

struct LoadError {
  LoadErrc code = LoadErrc::kNonFinite;
  std::string message() const;
};

// The load's share of the dynamics at one configuration of the motors.
struct LoadTerms {
  kinematics::FkSolution fk;      // the platform's pose there (warm-starts the next solve)
  Eigen::Matrix3d jacobian;       // omega = jacobian * q_dot (rad/s in the base frame per rad/s)
  Eigen::Matrix3d inertia_world;  // R I_body R^T, kg·m²
  Eigen::Matrix3d mass;           // J^T I_world J, kg·m² at the motors (the rotors' not included)
  Eigen::Vector3d gravity_torque;  // J^T (c_world x m g), N·m on each motor
  double potential = 0.0;          // -m g . c_world, J
};

class PlatformLoad {
 public:
  static Expected<PlatformLoad, LoadError> create(const kinematics::Kinematics& kinematics,
                                                  const kinematics::ActuationMap& actuation,
                                                  const LoadParams& params);

  const LoadParams& params() const noexcept { return params_; }

  // The terms at motor positions q; `near` (a solution close to q, e.g. the last step's)
  // warm-starts the forward kinematics. An error where the FK fails or J is singular or not finite.
  Expected<LoadTerms, kinematics::KinematicsError> at(
      const Eigen::Vector3d& q, const kinematics::FkSolution* near = nullptr) const noexcept;

  // tau_v = J^T (I_world J_dot q_dot + omega x I_world omega) at `terms`, given J_dot q_dot (the
  // caller knows how J moved).
  static Eigen::Vector3d velocity_product(
      const LoadTerms& terms, const Eigen::Vector3d& q_dot,
      const Eigen::Vector3d& jacobian_rate_times_q_dot) noexcept;

 private:
  PlatformLoad(const kinematics::Kinematics& kinematics, const kinematics::ActuationMap& actuation,
               const LoadParams& params);

  kinematics::Kinematics kinematics_;
  kinematics::ActuationMap actuation_;
  LoadParams params_;
  Eigen::Matrix3d theta_rate_per_motor_rate_;  // d theta / d q: the actuation map's, constant
};

}  // namespace bytewrist::emu
