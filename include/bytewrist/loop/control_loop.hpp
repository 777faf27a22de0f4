// The real-time control loop of the daemon: one cycle() per period, run() keeps the period with
// absolute deadlines. Each cycle: receive every pending reply (non-blocking), account for the
// replies that did not come, FK of the measured positions, the pending request, the fault checks,
// the newest setpoint, one frame per motor for the state (stop while ready or faulted, enable then
// operation control while enabling, operation control while enabled, damping then stop after a
// fault), publish the snapshot, record a sample. After begin() nothing in cycle() allocates.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/can/bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/control/fault_policy.hpp"
#include "bytewrist/loop/flight_recorder.hpp"
#include "bytewrist/loop/request_mailbox.hpp"
#include "bytewrist/loop/seqlock.hpp"
#include "bytewrist/loop/setpoint_slot.hpp"
#include "bytewrist/loop/status_record.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/rt/schedule.hpp"

namespace bytewrist::loop {

// The hand-over points between the loop and the other threads.
struct LoopChannels {
  SetpointSlot setpoints;
  RequestMailbox requests;
  Seqlock<StatusRecord> snapshot;
  std::atomic<bool> shutdown{false};  // set by the signal thread
};

class ControlLoop {
 public:
  // After a fault from enabling/enabled: this long of damping before the stop frames.
  static constexpr std::chrono::milliseconds kDamping{100};
  // Shutdown gives up waiting for the motors to confirm reset after this long.
  static constexpr std::chrono::seconds kStopTimeout{2};
  // clear_fault waits this many cycles for the replies to the clearing stop frames.
  static constexpr int kClearCycles = 3;
  // One frame outstanding per motor: while its reply is missing, the motor gets no new frame (each
  // cycle counts a miss), until the frame is given up after this many cycles and a new one goes.
  // So a reply is matched to the one frame it can answer, and late replies show up as misses.
  static constexpr int kReplyExpiryCycles = 2;

  ControlLoop(const config::Config& config, control::Controller& controller, can::CanBus& bus,
              LoopChannels& channels, FlightRecorder* recorder);

  // Enters ready, with the controller's measurement from start-up.
  void begin(MonotonicTime now);
  // One cycle at `now`.
  void cycle(MonotonicTime now);
  // Waits (at most until `deadline`) for the replies to this cycle's frames, so that a reply
  // counts as missed only when it did not come within the period.
  void await_replies(MonotonicTime deadline);
  // Cycles at the configured rate until stopping has finished; measures the wake-up timing.
  void run();

  control::DaemonState state() const noexcept { return state_; }
  bool finished() const noexcept { return finished_; }
  // Shutdown ended with every motor confirmed out of run mode.
  bool stopped_cleanly() const noexcept { return stopped_cleanly_; }
  const control::MotorObservations& observations() const noexcept { return motors_; }

 private:
  void receive_replies(MonotonicTime now);
  void apply(const robstride::Message& message, MonotonicTime now);
  void account_replies();
  control::BusHealth bus_health() const noexcept;
  void measure();
  void handle_request(MonotonicTime now);
  void finish_clearing(MonotonicTime now);
  void check_faults(MonotonicTime now);
  void latch(const control::FaultReason& reason, MonotonicTime now);
  void read_setpoint(MonotonicTime now);
  void act(MonotonicTime now, double dt);
  void send_operation(const std::array<robstride::OperationCommand, 3>& commands);
  void send_stop(bool clear_fault);
  void send_enable();
  void send(int motor, const CanFrame& frame, bool always = false);
  void command(const Eigen::Vector3d& target, double dt, MonotonicTime now);
  // Fills status_ for this cycle and publishes it; record() puts the same record in the recorder.
  void publish(MonotonicTime now, std::chrono::nanoseconds period);
  void record() noexcept;
  void answer(std::uint64_t sequence, control::Verdict verdict,
              const std::optional<control::FaultReason>& cause);

  const config::Config& config_;
  control::Controller& controller_;
  can::CanBus& bus_;
  LoopChannels& channels_;
  FlightRecorder* recorder_;

  std::array<robstride::BusMotor, 3> bus_motors_{};
  robstride::HostId host_;
  control::FaultLimits limits_{};
  std::chrono::nanoseconds period_;
  std::chrono::nanoseconds stale_;
  std::chrono::nanoseconds enable_timeout_;

  control::DaemonState state_ = control::DaemonState::starting;
  control::FaultLatch latch_;
  control::MotorObservations motors_{};
  std::array<int, 3> outstanding_{};  // cycles the motor's frame has waited; 0 = none
  std::array<bool, 3> answered_{};
  bool interface_lost_ = false;
  std::uint64_t unexpected_frames_ = 0;

  bool measured_ok_ = false;
  std::optional<control::PlausibilityError> measure_error_;

  // enabling / enabled
  MonotonicTime enable_started_{};
  std::array<bool, 3> enable_sent_{};
  std::uint64_t enable_sequence_ = 0;  // setpoints up to this one predate the enable: ignored
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  std::optional<control::CycleCommand> last_command_;
  bool was_enabled_ = false;

  // fault
  MonotonicTime damping_until_{};
  int clearing_cycles_ = 0;  // > 0 while a clear_fault is in progress
  std::uint64_t clearing_sequence_ = 0;

  // stopping
  bool stop_ramp_ = false;
  MonotonicTime stop_deadline_{};
  int cycles_since_stop_ = 0;
  bool finished_ = false;
  bool stopped_cleanly_ = false;

  Setpoint setpoint_{};
  bool setpoint_stale_ = false;

  // timing
  MonotonicTime last_cycle_{};
  std::chrono::nanoseconds wake_late_{0};
  std::chrono::nanoseconds wake_late_max_{0};
  std::uint64_t cycles_ = 0;
  rt::PeriodStats period_stats_;
  rt::PeriodSummary period_summary_{};
  std::uint64_t overruns_ = 0, skipped_ = 0;

  StatusRecord status_{};  // this cycle's, published and recorded
};

}  // namespace bytewrist::loop
