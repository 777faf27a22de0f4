// All emulated motors of one bus and the frames they have yet to send, in due order. Pure like the
// motors: the caller (main.cpp) owns the bus, the clock and the waiting. Without a load each motor
// steps its own physics when it needs to; with the platform's load the three motors are stepped
// together (loaded_motion.hpp) before any of them handles a frame, a tick or an injection.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/emu/emulated_motor.hpp"
#include "bytewrist/emu/loaded_motion.hpp"

namespace bytewrist::emu {

class Emulator {
 public:
  Emulator(const std::vector<MotorSetup>& motors, MonotonicTime now);
  // The three motors of a wrist (stages 1, 2, 3, in order; one integration step) under the
  // platform's load; std::invalid_argument for another count or mixed steps.
  Emulator(const std::vector<MotorSetup>& motors, MonotonicTime now, const PlatformLoad& load);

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
  // The load's motion (none without a load): its last pose, its steps without a pose.
  const std::optional<LoadedMotion>& loaded_motion() const { return loaded_; }

 private:
  void advance_loaded(MonotonicTime now);

  std::vector<EmulatedMotor> motors_;
  std::optional<LoadedMotion> loaded_;
  std::vector<Outgoing> pending_;  // unsorted; small
};

}  // namespace bytewrist::emu
