// The emulated drive's control laws outside operation control: run modes 1 (profile position, PP),
// 2 (velocity), 3 (current) and 5 (cyclic synchronous position, CSP) of
// docs/robstride-protocol.md §6. A plausible drive, not the firmware: the position modes and the
// velocity mode give a speed reference to one speed loop whose torque the current limit bounds;
// current mode applies kt · iq_ref. Pure: stepped with the physics, so deterministic.
#pragma once

#include <cstdint>

#include "bytewrist/emu/motor_physics.hpp"

namespace bytewrist::emu {

// N·m/A: RS05's 5.5 N·m at 11 A. The emulator reports iqf = torque / kt and applies kt · iq_ref.
inline constexpr double kTorqueConstant = 0.5;

// The values of run_mode (0x7005).
enum class RunMode : std::uint8_t {
  operation = 0,
  profile_position = 1,
  velocity = 2,
  current = 3,
  cyclic_position = 5,
};

// The run-mode parameters as the host wrote them (SI units, A for currents).
struct ModeParams {
  double loc_ref = 0;       // rad: CSP's target (PP's is latched per move: TrapezoidProfile)
  double spd_ref = 0;       // rad/s: velocity mode's target
  double iq_ref = 0;        // A: current mode's command
  double limit_spd = 0;     // rad/s: CSP's speed limit
  double limit_cur = 0;     // A: the current limit of velocity, PP and CSP
  double acc_rad = 0;       // rad/s²: velocity mode's acceleration
  double torque_limit = 0;  // N·m: limit_torque within the model's peak, every mode
};

// A trapezoid velocity profile (a triangle on a short move) to a target at a speed and
// acceleration taken when the move starts (PP: vel_max and acc_set cannot change mid-move). Each
// step the speed changes by at most acceleration · dt and never exceeds the speed; it brakes so as
// to stop on the target.
class TrapezoidProfile {
 public:
  void reset(double position);  // at rest there, no move
  void move_to(double target, double max_speed, double acceleration);
  void stop();  // a controlled stop: brake at the move's acceleration, the target where it rests
  void step(double dt);

  double position() const { return position_; }
  double velocity() const { return velocity_; }
  double target() const { return target_; }
  double max_speed() const { return max_speed_; }
  bool arrived() const { return position_ == target_ && velocity_ == 0.0; }

 private:
  double position_ = 0, velocity_ = 0, target_ = 0, max_speed_ = 0, acceleration_ = 0;
};

// The speed loop: integral on the speed error, proportional on the speed alone (no overshoot on a
// reference step), gains set from the inertia for a critically damped loop (poles at half the
// bandwidth). The integrator holds while the torque is at the limit.
class SpeedLoop {
 public:
  static constexpr double kBandwidth = 600.0;  // rad/s

  explicit SpeedLoop(double inertia);
  void reset() { integral_ = 0; }
  double torque(double reference, double velocity, double limit, double dt);

 private:
  double kp_, ki_;
  double integral_ = 0;
};

// One drive in run modes 1, 2, 3 and 5: the torque of each step.
class ModeDrive {
 public:
  static constexpr double kPositionGain = 40.0;  // 1/s, position error to speed (loc_kp's default)

  explicit ModeDrive(double inertia) : speed_loop_(inertia) {}

  // An enable in `mode` with the motor at `state`: every reference starts at rest where it is.
  void start(RunMode mode, const MotorState& state);
  // PP: loc_ref written, a move with the vel_max and acc_set of now.
  void move_to(double target, double vel_max, double acc_set);
  // PP: vel_max written as 0 during a move.
  void stop_move() { profile_.stop(); }

  double torque(const ModeParams& params, const MotorState& state, double dt);

  RunMode mode() const { return mode_; }
  const TrapezoidProfile& profile() const { return profile_; }
  double speed_reference() const { return speed_reference_; }

 private:
  RunMode mode_ = RunMode::operation;
  TrapezoidProfile profile_;
  SpeedLoop speed_loop_;
  double speed_reference_ = 0;  // what the speed loop was last asked for (velocity: the ramp)
};

}  // namespace bytewrist::emu
