// The three motors of a loaded wrist, stepped together: the platform's load (platform_load.hpp)
// couples their inertias, so one motor's acceleration depends on every motor's torque and they can
// no longer be integrated one by one. The same semi-implicit Euler step as MotorPhysics, with the
// same Coulomb friction per motor (it holds a motor at rest up to its breakaway torque and never
// reverses a velocity within a step), solved through the coupled mass matrix. J_dot is the
// backward difference of J over the last step (zero on the first step and after a fallback).
// Pure and allocation-free; deterministic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "bytewrist/emu/motor_physics.hpp"
#include "bytewrist/emu/platform_load.hpp"

namespace bytewrist::emu {

class LoadedMotion {
 public:
  explicit LoadedMotion(const PlatformLoad& load) : load_(load) {}

  // The velocities after one step of the three motors (their states and parameters; all of one
  // step length) with these drive torques, N·m. None where the load model has no answer at these
  // positions (the FK fails, J is singular, the mass matrix is not positive definite, a value is
  // not finite): the caller steps the motors uncoupled, each on its own inertia, and this counts
  // the step.
  std::optional<Eigen::Vector3d> velocities(const std::array<const MotorState*, 3>& states,
                                            const std::array<const PhysicsParams*, 3>& params,
                                            const Eigen::Vector3d& torque);

  const PlatformLoad& load() const { return load_; }
  // The terms of the last coupled step (its pose); none before it and after a fallback.
  const std::optional<LoadTerms>& last() const { return last_; }
  std::uint64_t uncoupled_steps() const { return uncoupled_steps_; }

 private:
  PlatformLoad load_;
  std::optional<LoadTerms> last_;
  std::uint64_t uncoupled_steps_ = 0;
};

}  // namespace bytewrist::emu
