#include "bytewrist/emu/loaded_motion.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace bytewrist::emu {

std::optional<Eigen::Vector3d> LoadedMotion::velocities(
    const std::array<const MotorState*, 3>& states,
    const std::array<const PhysicsParams*, 3>& params, const Eigen::Vector3d& torque) {
  const double dt = params[0]->step;
  Eigen::Vector3d q, v;
  for (int i = 0; i < 3; ++i) {
    q[i] = states[i]->position;
    v[i] = states[i]->velocity;
  }
  auto terms = last_ ? load_.at(q, &last_->fk) : load_.at(q);
  const auto fallback = [this]() -> std::optional<Eigen::Vector3d> {
    last_.reset();
    ++uncoupled_steps_;
    return std::nullopt;
  };
  if (!terms) return fallback();

  const Eigen::Vector3d jacobian_rate_times_v =
      last_ ? Eigen::Vector3d((terms->jacobian - last_->jacobian) / dt * v)
            : Eigen::Vector3d::Zero();
  const Eigen::Vector3d velocity_product =
      PlatformLoad::velocity_product(*terms, v, jacobian_rate_times_v);
  Eigen::Matrix3d mass = terms->mass;
  Eigen::Vector3d force;  // every force on each motor but its Coulomb friction
  for (int i = 0; i < 3; ++i) {
    mass(i, i) += params[i]->inertia;
    force[i] =
        torque[i] - params[i]->viscous * v[i] + terms->gravity_torque[i] - velocity_product[i];
  }
  // Coulomb friction as MotorPhysics has it, motor by motor: a motor at rest holds while the force
  // on it stays within its breakaway torque; a moving one (or one breaking away) feels the kinetic
  // friction against its motion.
  std::array<bool, 3> held{};
  Eigen::Vector3d friction;
  for (int i = 0; i < 3; ++i) {
    const double coulomb = params[i]->coulomb;
    held[i] = v[i] == 0.0 && std::abs(force[i]) <= coulomb;
    const double direction = v[i] != 0.0 ? std::copysign(1.0, v[i]) : std::copysign(1.0, force[i]);
    friction[i] = held[i] ? -force[i] : -coulomb * direction;
  }
  const Eigen::LLT<Eigen::Matrix3d> cholesky(mass);
  if (cholesky.info() != Eigen::Success) return fallback();
  const Eigen::Vector3d acceleration = cholesky.solve(force + friction);
  if (!acceleration.allFinite()) return fallback();

  Eigen::Vector3d next;
  for (int i = 0; i < 3; ++i) {
    const double stepped = v[i] + acceleration[i] * dt;
    const bool reversed = v[i] != 0.0 && std::signbit(stepped) != std::signbit(v[i]);
    next[i] = held[i] || reversed ? 0.0 : stepped;
  }
  last_ = *terms;
  return next;
}

}  // namespace bytewrist::emu
