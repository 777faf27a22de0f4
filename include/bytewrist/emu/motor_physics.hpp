// The mechanics and heat of one emulated motor with its load: a rigid inertia with viscous and
// Coulomb friction, driven by the drive's operation-control law, integrated with a fixed step.
// Pure: time enters only as step counts, so the model is deterministic and testable.
#pragma once

#include <string>

namespace bytewrist::emu {

// Plausible values for a RobStride RS05 driving one light linkage of the wrist (printed at start,
// settable from the command line). RS05: 5.5 N·m peak, 480 rpm no-load (≈ 50 rad/s).
struct PhysicsParams {
  double inertia = 5.0e-4;          // kg·m², rotor + linkage + what rides on it
  double viscous = 0.02;            // N·m·s/rad
  double coulomb = 0.03;            // N·m, kinetic friction (also the breakaway torque)
  double ambient = 25.0;            // °C
  double heating = 0.05;            // °C/s per (N·m)², copper losses
  double cooling_time = 60.0;       // s, thermal time constant toward ambient
  double over_temperature = 135.0;  // °C, fault threshold (RS05, CN manual)
  double step = 1.0e-4;             // s, integration step (10 kHz)

  std::string describe() const;
};

// What the drive applies: the operation-control law (docs/robstride-protocol.md §5) and its torque
// limit.
struct TorqueCommand {
  double position = 0, velocity = 0, kp = 0, kd = 0, torque = 0;
  double limit = 0;  // |τ| ≤ limit (N·m); 0 = no torque (drive disabled)
};

struct MotorState {
  double position = 0;     // rad (motor side, after the zero)
  double velocity = 0;     // rad/s
  double torque = 0;       // N·m, applied by the drive in the last step
  double temperature = 0;  // °C
};

class MotorPhysics {
 public:
  explicit MotorPhysics(const PhysicsParams& params);

  const PhysicsParams& params() const { return params_; }
  const MotorState& state() const { return state_; }

  // Advances `steps` fixed steps with the command held.
  void advance(long steps, const TorqueCommand& command);
  // Advances `steps` fixed steps under a drive law that picks each step's torque (N·m, already
  // limited) from the state and the step length: the run modes of drive_modes.hpp.
  template <class TorqueLaw>
  void advance_under(long steps, TorqueLaw&& torque_of) {
    for (long i = 0; i < steps; ++i) integrate(torque_of(state_, params_.step));
  }

  void set_position(double position) { state_.position = position; }
  void set_temperature(double temperature) { state_.temperature = temperature; }
  // A jammed shaft stays where it is whatever the torque (the torque still heats the winding).
  void set_jammed(bool jammed) {
    jammed_ = jammed;
    if (jammed) state_.velocity = 0.0;
  }

  // The operation-control law's torque at the present state (0 with the drive disabled).
  double torque_of(const TorqueCommand& command) const;
  // One step whose new velocity was found elsewhere (the coupled motion of a loaded wrist,
  // loaded_motion.hpp): the torque applied, the position moved, the heat.
  void take_step(double torque, double velocity);
  // One step with this torque applied, this motor's inertia on its own.
  void integrate(double torque);

 private:
  void step(const TorqueCommand& command);
  PhysicsParams params_;
  MotorState state_;
  bool jammed_ = false;
};

}  // namespace bytewrist::emu
