// The real-time control loop of the daemon, one cycle() per period, in six steps:
//   link.read     everything that arrived since the last cycle, in one batched receive, into the
//                 motors' observations; FK of the measured positions;
//   supervisor    control::Supervisor decides (every state transition, the requests, the fault
//                 checks) what the motors are commanded and whether frames go out;
//   targets       the held pose, the newest setpoint or the trajectory followed (sampled one period
//                 ahead: docs/trajectories.md);
//   controller    control::Controller turns the target into guarded commands;
//   link.send     the cycle's three frames in one batched send, reported back to the supervisor;
//   publish       the one place that fills the status record: the snapshot and the flight recorder.
// run() sleeps to absolute deadlines and reads the clock once per cycle: with the two batched bus
// calls that is four system calls a cycle. Every motor gets a frame every cycle (a late reply
// costs no frame). After begin() nothing in cycle() allocates.
#pragma once

#include <atomic>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/config/loop_settings.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/control/supervisor.hpp"
#include "bytewrist/loop/cycle_timer.hpp"
#include "bytewrist/loop/flight_recorder.hpp"
#include "bytewrist/loop/gains_slot.hpp"
#include "bytewrist/loop/motor_link.hpp"
#include "bytewrist/loop/request_mailbox.hpp"
#include "bytewrist/loop/seqlock.hpp"
#include "bytewrist/loop/setpoint_slot.hpp"
#include "bytewrist/loop/status_record.hpp"
#include "bytewrist/loop/target_source.hpp"
#include "bytewrist/loop/trajectory_exchange.hpp"

namespace bytewrist::loop {

// The hand-over points between the loop and the other threads.
struct LoopChannels {
  SetpointSlot setpoints;
  // A trajectory's order is the number of setpoints written before it: a later setpoint ends it.
  TrajectoryExchange trajectories;
  RequestMailbox requests;
  GainsSlot gains;  // applied at the next cycle; the snapshot's gains_applied says which
  Seqlock<StatusRecord> snapshot;
  std::atomic<bool> shutdown{false};  // set by the signal thread
};

class ControlLoop {
 public:
  ControlLoop(const config::Config& config, control::Controller& controller, can::CanBus& bus,
              LoopChannels& channels, FlightRecorder* recorder);
  ControlLoop(const config::LoopSettings& settings, control::Controller& controller,
              can::CanBus& bus, LoopChannels& channels, FlightRecorder* recorder);

  // Enters ready, with the controller's measurement from start-up.
  void begin(MonotonicTime now);
  // One cycle at `now`.
  void cycle(MonotonicTime now);
  // Cycles at the configured rate until stopping has finished; measures the wake-up timing.
  void run();

  control::DaemonState state() const noexcept { return supervisor_.state(); }
  bool finished() const noexcept { return supervisor_.finished(); }
  // Shutdown ended with every motor confirmed out of run mode.
  bool stopped_cleanly() const noexcept { return supervisor_.stopped_cleanly(); }
  const control::MotorObservations& observations() const noexcept { return link_.motors(); }

 private:
  void measure();
  // Gains changed since the table applied last go to the controller (its next step uses them).
  void take_gains();
  control::CycleInputs inputs(MonotonicTime now, const CycleTime& time);
  // What a decision changes beyond the frames: the command path restarted at an enable, the
  // ramp's target, fault words forgotten, a recorder dump, the answer to a request. True when an
  // enable found no measurement to start from.
  bool act_on(const control::Decision& decision);
  // The controller's step for the decided drive, as the frames to send and their report.
  Outgoing command(const control::Decision& decision, const CycleTime& time,
                   control::SendReport& report);
  void send(const Outgoing& out, control::SendReport& report);
  void publish(MonotonicTime now, const CycleTime& time, const control::Decision& decision,
               bool fault_latched);

  std::chrono::nanoseconds period_;
  control::Controller& controller_;
  LoopChannels& channels_;
  FlightRecorder* recorder_;
  MotorLink link_;
  control::Supervisor supervisor_;
  TargetSource targets_;
  CycleTimer timer_;
  bool measured_ok_ = false;
  std::optional<control::CycleCommand> last_command_;
  std::uint64_t gains_applied_ = 0;  // the sequence of the gains table applied last
  StatusRecord status_{};            // this cycle's, published and recorded
};

}  // namespace bytewrist::loop
