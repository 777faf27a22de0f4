#include "bytewrist/emu/emulator.hpp"

#include <algorithm>

namespace bytewrist::emu {

Emulator::Emulator(const std::vector<MotorSetup>& motors, MonotonicTime now) {
  for (const MotorSetup& setup : motors) motors_.emplace_back(setup, now);
}

void Emulator::on_frame(const CanFrame& frame, MonotonicTime now) {
  for (EmulatedMotor& motor : motors_) motor.on_frame(frame, now, pending_);
}

void Emulator::tick(MonotonicTime now) {
  for (EmulatedMotor& motor : motors_) motor.tick(now, pending_);
}

Status<InjectionError> Emulator::inject(const Injection& injection, MonotonicTime now) {
  bool found = false;
  for (EmulatedMotor& motor : motors_) {
    if (injection.motor < 0 || motor.id() == injection.motor) {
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
