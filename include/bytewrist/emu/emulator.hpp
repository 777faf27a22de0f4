// All emulated motors of one bus and the frames they have yet to send, in due order. Pure like the
// motors: the caller (main.cpp) owns the bus, the clock and the waiting.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bytewrist/emu/emulated_motor.hpp"

namespace bytewrist::emu {

class Emulator {
 public:
  Emulator(const std::vector<MotorSetup>& motors, MonotonicTime now);

  void on_frame(const CanFrame& frame, MonotonicTime now);
  void tick(MonotonicTime now);
  // Applies an injection to its motor (or all); an error names an unknown motor.
  Status<InjectionError> inject(const Injection& injection, MonotonicTime now);

  // The frames due by `now`, in due order, removed from the queue.
  std::vector<CanFrame> take_due(MonotonicTime now);
  // When the next frame is due or a motor next needs a tick.
  MonotonicTime next_wake(MonotonicTime now) const;
  // When the first queued reply is due; empty when none is queued.
  std::optional<MonotonicTime> next_reply_due() const;
  // The latest due time of the queued replies due before `limit` (`limit` itself when none is).
  MonotonicTime last_reply_due_before(MonotonicTime limit) const;

  const std::vector<EmulatedMotor>& motors() const { return motors_; }

 private:
  std::vector<EmulatedMotor> motors_;
  std::vector<Outgoing> pending_;  // unsorted; small
};

}  // namespace bytewrist::emu
