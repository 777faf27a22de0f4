// The real-time control loop of the daemon, one cycle() per period as read → update → write:
//   read    everything that arrived since the last cycle, in one batched receive: the replies to
//           the last cycle's frames (a motor that sent none missed one);
//   update  FK of the measured positions; the supervisor (control::Supervisor: every state
//           transition, the requests, the fault checks) decides what the motors get; the
//           controller turns the newest setpoint, or the trajectory being followed (sampled one
//           period ahead: docs/trajectories.md), into guarded commands;
//   write   the cycle's three frames in one batched send; publish the snapshot, record a sample.
// run() sleeps to absolute deadlines and reads the clock once per cycle: with the two batched bus
// calls that is four system calls a cycle. Every motor gets a frame every cycle (a late reply
// costs no frame). After begin() nothing in cycle() allocates.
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
#include "bytewrist/control/supervisor.hpp"
#include "bytewrist/control/velocity_scale.hpp"
#include "bytewrist/loop/flight_recorder.hpp"
#include "bytewrist/loop/request_mailbox.hpp"
#include "bytewrist/loop/seqlock.hpp"
#include "bytewrist/loop/setpoint_slot.hpp"
#include "bytewrist/loop/status_record.hpp"
#include "bytewrist/loop/trajectory_exchange.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/robstride/turn_tracker.hpp"
#include "bytewrist/rt/schedule.hpp"

namespace bytewrist::loop {

// The hand-over points between the loop and the other threads.
struct LoopChannels {
  SetpointSlot setpoints;
  // A trajectory's order is the number of setpoints written before it: a later setpoint ends it.
  TrajectoryExchange trajectories;
  RequestMailbox requests;
  Seqlock<StatusRecord> snapshot;
  std::atomic<bool> shutdown{false};  // set by the signal thread
};

class ControlLoop {
 public:
  ControlLoop(const config::Config& config, control::Controller& controller, can::CanBus& bus,
              LoopChannels& channels, FlightRecorder* recorder);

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
  const control::MotorObservations& observations() const noexcept { return motors_; }

 private:
  // The gap since the last cycle when it was the loop's own stall (else 0).
  std::chrono::nanoseconds discount_own_stall(std::chrono::nanoseconds period);
  void read(MonotonicTime now);
  void apply(const robstride::Message& message, MonotonicTime now);
  control::BusHealth bus_health() const noexcept;
  void measure();
  void take_decision(const control::Decision& decision, MonotonicTime now);
  void read_setpoint(MonotonicTime now);
  // Takes submitted trajectories, switches to one when it is due, and samples the one followed
  // into target_ and target_rate_.
  void follow_trajectory(MonotonicTime now);
  void drop_trajectories();
  void write(control::Drive drive, double dt, MonotonicTime now);
  // The frames of one drive into frames_; the drive actually sent (a command that failed its
  // guard is replaced by stop frames).
  control::Drive encode(control::Drive drive, double dt, MonotonicTime now);
  bool encode_command(const Eigen::Vector3d& target, const Eigen::Vector3d& target_rate, double dt,
                      MonotonicTime now);
  void encode_operation(const std::array<robstride::OperationCommand, 3>& commands);
  void encode_stop(bool clear_fault);
  void encode_operation_mode();
  void encode_enable();
  // Fills status_ for this cycle and publishes it; record() puts the same record in the recorder.
  void publish(MonotonicTime now, std::chrono::nanoseconds period);
  void record() noexcept;
  void answer(const control::Answer& answer);

  const config::Config& config_;
  control::Controller& controller_;
  can::CanBus& bus_;
  LoopChannels& channels_;
  FlightRecorder* recorder_;

  std::array<robstride::BusMotor, 3> bus_motors_{};
  robstride::HostId host_;
  std::chrono::nanoseconds period_;
  std::chrono::nanoseconds stale_;

  control::Supervisor supervisor_;
  control::MotorObservations motors_{};
  std::array<robstride::TurnTracker, 3> turns_{};  // each motor's turns across its field's wraps
  std::array<control::VelocityScaleEstimator, 3> velocity_scales_{};
  std::array<bool, 3> sent_{};      // the motor got a frame last cycle: a reply is due
  std::array<bool, 3> answered_{};  // a status reply from it came in this cycle's read
  static constexpr int kMaxReadBatches = 4;
  std::array<CanFrame, 16> received_{};
  std::array<CanFrame, 3> frames_{};
  std::uint64_t unexpected_frames_ = 0;

  bool measured_ok_ = false;

  std::uint64_t enable_sequence_ = 0;  // setpoints up to this one predate the enable: ignored
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_rate_ = Eigen::Vector3d::Zero();  // a trajectory's; zero for a setpoint
  std::optional<Eigen::Vector3d> reference_now_;           // the trajectory at the cycle's time
  std::optional<control::CycleCommand> last_command_;

  // The trajectory followed and those waiting for their start, in order of start.
  control::Trajectory* trajectory_ = nullptr;
  std::array<control::Trajectory*, TrajectoryExchange::kPlans> waiting_{};
  std::size_t waiting_count_ = 0;
  bool lagging_ = false;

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
  std::uint64_t stalls_ = 0;
  std::chrono::nanoseconds longest_stall_{0};

  StatusRecord status_{};  // this cycle's, published and recorded
};

}  // namespace bytewrist::loop
