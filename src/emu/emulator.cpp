#include "bytewrist/emu/emulator.hpp"

#include <algorithm>
#include <stdexcept>

namespace bytewrist::emu {

Emulator::Emulator(const std::vector<MotorSetup>& motors, MonotonicTime now) {
  for (const MotorSetup& setup : motors) motors_.emplace_back(setup, now);
}

Emulator::Emulator(const std::vector<MotorSetup>& motors, MonotonicTime now,
                   const PlatformLoad& load)
    : Emulator(motors, now) {
  if (motors_.size() != 3) throw std::invalid_argument("the platform's load needs three motors");
  if (motors[1].physics.step != motors[0].physics.step ||
      motors[2].physics.step != motors[0].physics.step) {
    throw std::invalid_argument("the platform's load needs one integration step for all motors");
  }
  loaded_.emplace(load);
}

// Each motor's own advance to `now` then finds nothing left to do: the steps here are the same
// whole steps from the same start.
void Emulator::advance_loaded(MonotonicTime now) {
  if (!loaded_) return;
  const long steps = motors_[0].steps_to(now);
  const std::array<const MotorState*, 3> states{&motors_[0].state(), &motors_[1].state(),
                                                &motors_[2].state()};
  const std::array<const PhysicsParams*, 3> params{
      &motors_[0].physics_params(), &motors_[1].physics_params(), &motors_[2].physics_params()};
  for (long k = 0; k < steps; ++k) {
    Eigen::Vector3d torque;
    for (int i = 0; i < 3; ++i) torque[i] = motors_[i].drive_torque();
    const std::optional<Eigen::Vector3d> velocity = loaded_->velocities(states, params, torque);
    for (int i = 0; i < 3; ++i) {
      if (velocity) {
        motors_[i].take_step(torque[i], (*velocity)[i]);
      } else {
        motors_[i].take_uncoupled_step(torque[i]);
      }
    }
  }
}

void Emulator::on_frame(const CanFrame& frame, MonotonicTime now) {
  advance_loaded(now);
  for (EmulatedMotor& motor : motors_) motor.on_frame(frame, now, pending_);
}

void Emulator::tick(MonotonicTime now) {
  advance_loaded(now);
  for (EmulatedMotor& motor : motors_) motor.tick(now, pending_);
}

Status<InjectionError> Emulator::inject(const Injection& injection, MonotonicTime now) {
  advance_loaded(now);
  bool found = false;
  for (std::size_t slot = 0; slot < motors_.size(); ++slot) {
    EmulatedMotor& motor = motors_[slot];
    const bool chosen = injection.slot >= 0 ? static_cast<std::size_t>(injection.slot) == slot
                                            : injection.motor < 0 || motor.id() == injection.motor;
    if (chosen) {
      motor.inject(injection, now, pending_);
      found = true;
    }
  }
  if (!found) {
    return unexpected(
        InjectionError{.code = InjectionErrc::kNoSuchMotor, .motor = injection.motor});
  }
  return Ok{};
}

std::vector<CanFrame> Emulator::take_due(MonotonicTime now) {
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const Outgoing& a, const Outgoing& b) { return a.due < b.due; });
  std::vector<CanFrame> due;
  auto split = std::find_if(pending_.begin(), pending_.end(),
                            [now](const Outgoing& o) { return o.due > now; });
  for (auto it = pending_.begin(); it != split; ++it) due.push_back(it->frame);
  pending_.erase(pending_.begin(), split);
  return due;
}

std::optional<MonotonicTime> Emulator::next_reply_due() const {
  std::optional<MonotonicTime> first;
  for (const Outgoing& o : pending_) {
    if (!first || o.due < *first) first = o.due;
  }
  return first;
}

MonotonicTime Emulator::last_reply_due_before(MonotonicTime limit) const {
  std::optional<MonotonicTime> last;
  for (const Outgoing& o : pending_) {
    if (o.due < limit && (!last || o.due > *last)) last = o.due;
  }
  return last.value_or(limit);
}

MonotonicTime Emulator::next_wake(MonotonicTime now) const {
  MonotonicTime next = now + std::chrono::milliseconds(20);
  for (const EmulatedMotor& motor : motors_) next = std::min(next, motor.next_event(now));
  for (const Outgoing& o : pending_) next = std::min(next, o.due);
  return next;
}

}  // namespace bytewrist::emu
