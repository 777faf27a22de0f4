// The loop's link to the three motors on the bus: what it sends them and what they answer. Its
// face is two calls a cycle:
//   read()  everything that arrived since the last cycle, in one batched receive (drained a few
//           batches deep after a burst), into the motors' observations: their modes, faults and
//           multi-turn positions (turn trackers across the position field's wraps), the velocity
//           scale estimates, and whether each answered the frame it was sent last cycle;
//   send()  a cycle's three frames, encoded from what the supervisor decided, in one batched send;
//           returns how many went out (in motor order).
// The read-backs of each drive's DriveSetup (the enable's, the probes') are compared here with
// what was written, into the observations.
// It counts frames that are not replies from its motors. Allocation-free after construction.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/base/time.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/config/loop_settings.hpp"
#include "bytewrist/control/fault_policy.hpp"
#include "bytewrist/control/velocity_scale.hpp"
#include "bytewrist/robstride/drive_setup.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/turn_tracker.hpp"

namespace bytewrist::loop {

// A cycle's frames, one per motor.
struct Outgoing {
  enum class Kind : std::uint8_t {
    stop,           // reset frames
    stop_clearing,  // reset frames that also clear the drives' fault latches
    configure,      // DriveSetup[step] written to each drive, or (step >= 3) read back
    probe,          // canTimeout read back from each drive
    enable,         // enable frames
    operation,      // operation control: `commands`
  };
  Kind kind = Kind::stop;
  std::array<robstride::OperationCommand, 3> commands{};
  int step = 0;  // configure: control::Decision::setup_step
};

class MotorLink {
 public:
  MotorLink(const config::LinkSettings& settings, can::CanBus& bus);

  // Start-up has just heard every motor at `positions` (or, without them, only that they are
  // there): their first feedback, and turn 0 of each motor's position.
  void start(const std::array<double, 3>* positions, MonotonicTime now);
  // The loop was not run for `gap` beyond one period: that gap is not the motors' silence (their
  // replies to the frames sent before it may only just be coming).
  void discount(std::chrono::nanoseconds gap);
  void read(MonotonicTime now);
  std::size_t send(const Outgoing& out);

  const control::MotorObservations& motors() const noexcept { return motors_; }
  // The type-21 fault words are stale once a clear_fault begins.
  void forget_fault_words() noexcept;
  const control::VelocityScaleEstimator& velocity_scale(std::size_t i) const noexcept {
    return velocity_scales_[i];
  }
  robstride::MotorId id(std::size_t i) const noexcept { return settings_.motors[i].id; }
  control::BusHealth health() const noexcept;
  can::BusState bus_state() const { return bus_.state(); }
  const can::BusCounters& bus_counters() const { return bus_.counters(); }
  std::uint64_t unexpected_frames() const noexcept { return unexpected_frames_; }
  // Command frames to the wrist's motors that this daemon did not send: how many in all, and the
  // newest of the last read().
  std::uint64_t foreign_frames() const noexcept { return foreign_frames_; }
  const std::optional<control::ForeignCommand>& foreign() const noexcept { return foreign_; }

 private:
  void apply(const robstride::Message& message, MonotonicTime now);
  void note_if_foreign(const CanFrame& frame) noexcept;
  void note_read_back(control::MotorObservation& m, const robstride::DriveSetup& setup,
                      const robstride::ReadParamReply& reply) noexcept;
  void encode(const Outgoing& out);

  config::LinkSettings settings_;
  can::CanBus& bus_;
  control::MotorObservations motors_{};
  std::array<robstride::TurnTracker, 3> turns_{};
  std::array<control::VelocityScaleEstimator, 3> velocity_scales_{};
  std::array<bool, 3> sent_{};      // the motor got a frame last cycle: a reply is due
  std::array<bool, 3> answered_{};  // a status reply from it came in this cycle's read
  static constexpr int kMaxReadBatches = 4;
  std::array<CanFrame, 16> received_{};
  std::array<CanFrame, 3> frames_{};
  std::uint64_t unexpected_frames_ = 0;
  std::uint64_t foreign_frames_ = 0;
  std::optional<control::ForeignCommand> foreign_;
};

}  // namespace bytewrist::loop
