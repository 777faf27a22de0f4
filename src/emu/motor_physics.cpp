#include "bytewrist/emu/motor_physics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bytewrist::emu {

std::string PhysicsParams::describe() const {
  char text[320];
  std::snprintf(text, sizeof text,
                "inertia %.3g kg·m², viscous %.3g N·m·s/rad, coulomb %.3g N·m, ambient %.1f °C, "
                "heating %.3g °C/s/(N·m)², cooling time %.3g s, over-temperature %.1f °C, step "
                "%.3g s",
                inertia, viscous, coulomb, ambient, heating, cooling_time, over_temperature, step);
  return text;
}

MotorPhysics::MotorPhysics(const PhysicsParams& params) : params_(params) {
  state_.temperature = params.ambient;
}

void MotorPhysics::advance(long steps, const TorqueCommand& command) {
  for (long i = 0; i < steps; ++i) step(command);
}

double MotorPhysics::torque_of(const TorqueCommand& command) const {
  if (command.limit <= 0) return 0;
  const double tau = command.kp * (command.position - state_.position) +
                     command.kd * (command.velocity - state_.velocity) + command.torque;
  return std::clamp(tau, -command.limit, command.limit);
}

void MotorPhysics::step(const TorqueCommand& command) {
  integrate(torque_of(command));
}

void MotorPhysics::integrate(double tau) {
  const double dt = params_.step;

  // Semi-implicit Euler. Coulomb friction opposes motion; at rest it holds up to its breakaway
  // value, and it never reverses the velocity within one step (it stops the motor instead).
  double v = state_.velocity;
  const double driven = tau - params_.viscous * v;
  if (v == 0.0 && std::abs(driven) <= params_.coulomb) {
    v = 0.0;
  } else {
    const double direction = v != 0.0 ? std::copysign(1.0, v) : std::copysign(1.0, driven);
    const double next = v + (driven - params_.coulomb * direction) / params_.inertia * dt;
    v = (v != 0.0 && std::signbit(next) != std::signbit(v)) ? 0.0 : next;
  }
  take_step(tau, v);
}

void MotorPhysics::take_step(double tau, double v) {
  const double dt = params_.step;
  if (jammed_) v = 0.0;
  state_.torque = tau;
  state_.velocity = v;
  state_.position += v * dt;

  state_.temperature += (params_.heating * tau * tau -
                         (state_.temperature - params_.ambient) / params_.cooling_time) *
                        dt;
}

}  // namespace bytewrist::emu
