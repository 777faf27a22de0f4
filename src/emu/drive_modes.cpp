#include "bytewrist/emu/drive_modes.hpp"

#include <algorithm>
#include <cmath>

namespace bytewrist::emu {

namespace {

constexpr double kRounding = 1e-9;  // relative: what the sums of a long move lose to rounding

double toward(double from, double to, double max_change) {
  return from + std::clamp(to - from, -max_change, max_change);
}

}  // namespace

void TrapezoidProfile::reset(double position) {
  position_ = target_ = position;
  velocity_ = 0;
}

void TrapezoidProfile::move_to(double target, double max_speed, double acceleration) {
  target_ = target;
  max_speed_ = std::max(0.0, max_speed);
  acceleration_ = std::max(0.0, acceleration);
}

void TrapezoidProfile::stop() {
  if (acceleration_ <= 0) return;  // it could not brake: the move goes on
  const double braking = velocity_ * velocity_ / (2 * acceleration_);
  target_ = position_ + std::copysign(braking, velocity_);
  max_speed_ = std::abs(velocity_);
}

void TrapezoidProfile::step(double dt) {
  if (arrived()) return;
  const double remaining = target_ - position_;
  const double dv = acceleration_ * dt;
  // Landing: from one speed step (rounding aside) the drive may stop, and this step gets there.
  if (std::abs(velocity_) <= dv * (1 + kRounding) &&
      (target_ - (position_ + velocity_ * dt)) * remaining <= 0) {
    position_ = target_;
    velocity_ = 0;
    return;
  }
  // The speed from which braking in steps of dv stops on the target: v·dt per step over
  // (v/dv + 1) steps covers v²/(2a) + v·dt/2.
  const double braking_speed =
      std::sqrt(dv * dv / 4 + 2 * acceleration_ * std::abs(remaining)) - dv / 2;
  const double wanted = std::copysign(std::min(max_speed_, braking_speed), remaining);
  velocity_ = toward(velocity_, wanted, dv);
  const double next = position_ + velocity_ * dt;
  position_ = (target_ - next) * remaining < 0 ? target_ : next;  // never past the target
}

SpeedLoop::SpeedLoop(double inertia)
    : kp_(inertia * kBandwidth), ki_(inertia * kBandwidth * kBandwidth / 4) {}

double SpeedLoop::torque(double reference, double velocity, double limit, double dt) {
  const double error = reference - velocity;
  const double unlimited = ki_ * (integral_ + error * dt) - kp_ * velocity;
  const double tau = std::clamp(unlimited, -limit, limit);
  // Integrate only while that does not drive the torque further into the limit.
  if (tau == unlimited || (unlimited > limit) != (error > 0)) integral_ += error * dt;
  return tau;
}

void ModeDrive::start(RunMode mode, const MotorState& state) {
  mode_ = mode;
  profile_.reset(state.position);
  speed_loop_.reset();
  speed_reference_ = 0;
}

void ModeDrive::move_to(double target, double vel_max, double acc_set) {
  profile_.move_to(target, vel_max, acc_set);
}

double ModeDrive::torque(const ModeParams& params, const MotorState& state, double dt) {
  const double torque_limit = std::max(0.0, params.torque_limit);
  const double current_limit = std::clamp(kTorqueConstant * params.limit_cur, 0.0, torque_limit);
  switch (mode_) {
    case RunMode::current:
      return std::clamp(kTorqueConstant * params.iq_ref, -torque_limit, torque_limit);
    case RunMode::velocity:
      speed_reference_ =
          toward(speed_reference_, params.spd_ref, std::max(0.0, params.acc_rad) * dt);
      break;
    case RunMode::cyclic_position: {
      const double limit = std::max(0.0, params.limit_spd);
      speed_reference_ =
          std::clamp(kPositionGain * (params.loc_ref - state.position), -limit, limit);
      break;
    }
    case RunMode::profile_position: {
      profile_.step(dt);
      const double limit = profile_.max_speed();
      speed_reference_ =
          std::clamp(profile_.velocity() + kPositionGain * (profile_.position() - state.position),
                     -limit, limit);
      break;
    }
    case RunMode::operation:
      return 0;  // operation control is MotorPhysics' own law
  }
  return speed_loop_.torque(speed_reference_, state.velocity, current_limit, dt);
}

}  // namespace bytewrist::emu
