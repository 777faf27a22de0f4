#include "bytewrist/loop/control_loop.hpp"
#include "bytewrist/config/controller_settings.hpp"

#include <algorithm>
#include <cmath>

#include "bytewrist/robstride/params.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::loop {

namespace {

using std::chrono::nanoseconds;

nanoseconds from_seconds(double seconds) {
  return nanoseconds(static_cast<std::int64_t>(seconds * 1e9));
}

double milliseconds_between(MonotonicTime from, MonotonicTime to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

std::array<double, 3> to_array(const Eigen::Vector3d& v) {
  return {v[0], v[1], v[2]};
}

control::FaultLimits fault_limits(const config::Config& config) {
  control::FaultLimits limits;
  limits.feedback_timeout = from_seconds(config.timeouts.feedback);
  // In a row: as many cycles as the feedback timeout spans (at least 3); in the window of the last
  // 64 commands: more than half (losing most replies; an occasional stall of a slow host is not).
  limits.max_misses_in_a_row = std::max<std::uint32_t>(
      3, static_cast<std::uint32_t>(config.timeouts.feedback * config.loop.rate_hz));
  limits.max_recent_misses = 32;
  return limits;
}

control::SupervisorTiming supervisor_timing(const config::Config& config) {
  control::SupervisorTiming timing;
  timing.enable_timeout = from_seconds(config.timeouts.startup);
  timing.motor_can_timeout = from_seconds(config.timeouts.motor_can_timeout);
  return timing;
}

}  // namespace

ControlLoop::ControlLoop(const config::Config& config, control::Controller& controller,
                         can::CanBus& bus, LoopChannels& channels, FlightRecorder* recorder)
    : config_(config),
      controller_(controller),
      bus_(bus),
      channels_(channels),
      recorder_(recorder),
      host_(static_cast<robstride::HostId>(config.can.host_id)),
      period_(from_seconds(1.0 / config.loop.rate_hz)),
      stale_(from_seconds(config.timeouts.setpoint_stale)),
      supervisor_(fault_limits(config), supervisor_timing(config)) {
  for (int i = 0; i < 3; ++i) {
    bus_motors_[i].id = static_cast<robstride::MotorId>(config.motors[i].id);
    bus_motors_[i].ranges = *robstride::find_model(config.motors[i].model);
    // A report can be up to a feedback timeout old when it is read (older, the motor is silent).
    turns_[i] =
        robstride::TurnTracker(bus_motors_[i].ranges, from_seconds(config.timeouts.feedback));
    const auto [low, high] = config::motor_travel(config, static_cast<std::size_t>(i));
    turns_[i].set_travel(low, high);
  }
}

void ControlLoop::begin(MonotonicTime now) {
  supervisor_.begin();
  measured_ok_ = controller_.measured().has_value();
  if (measured_ok_) hold_ = controller_.measured()->fk.rpy;
  // Start-up has just heard every motor: that is their first feedback (and their positions, so the
  // first cycles measure the real pose, never zeros).
  for (int i = 0; i < 3; ++i) {
    motors_[i].seen = true;
    motors_[i].last_feedback = now;
    if (measured_ok_) {
      motors_[i].position = controller_.measured()->motor[i];
      turns_[i].start(motors_[i].position, now);  // turn 0: docs/SAFETY.md, "Position wraps"
    }
  }
  last_cycle_ = now;
  setpoint_ = channels_.setpoints.read_or(setpoint_);
  publish(now, nanoseconds(0));
}

void ControlLoop::cycle(MonotonicTime now) {
  const nanoseconds period = cycles_ == 0 ? period_ : now - last_cycle_;
  // A stall never turns into a jump: the shaper advances at most one period per cycle, so one
  // cycle's step (and any mix of two cycles' positions on the bus) stays what the rate allows.
  const double dt =
      std::chrono::duration<double>(std::clamp(period, nanoseconds(0), period_)).count();
  last_cycle_ = now;
  ++cycles_;
  const nanoseconds stall = discount_own_stall(period);

  read(now);
  measure();
  control::CycleInputs inputs;
  inputs.now = now;
  inputs.motors = &motors_;
  inputs.bus = bus_health();
  inputs.measured_ok = measured_ok_;
  inputs.shutdown = channels_.shutdown.load(std::memory_order_acquire);
  inputs.own_stall = stall;
  control::Request request{};
  std::uint64_t sequence = 0;
  if (channels_.requests.take(request, sequence)) {
    inputs.request = control::PendingRequest{request, sequence};
  }
  const control::Decision decision = supervisor_.cycle(inputs);
  take_decision(decision, now);
  read_setpoint(now);
  follow_trajectory(now);
  write(decision.drive, dt, now);
  publish(now, period);
  record();
}

nanoseconds ControlLoop::discount_own_stall(nanoseconds period) {
  // A cycle a whole period late or more: this process or the host did not run the loop. The gap
  // is the loop's stall, not the motors' silence: it does not count towards their feedback ages
  // (their replies to the frames sent before it may only just be coming), so a motor is silent
  // only when it did not answer through feedback_timeout of the loop actually running.
  if (cycles_ <= 1 || period < 2 * period_) return nanoseconds(0);
  for (auto& m : motors_) m.last_feedback += period - period_;
  ++stalls_;
  longest_stall_ = std::max(longest_stall_, period);
  return period;
}

void ControlLoop::read(MonotonicTime now) {
  // Replies arrive stamped with this cycle's time: the cycle is when the loop learns of them, and
  // a stall of the loop itself then never looks like a silent motor.
  // Normally one batch; a burst (error frames count towards a batch) is drained a few batches
  // deep, so that the replies never queue behind it.
  for (int batch = 0; batch < kMaxReadBatches; ++batch) {
    const auto received = bus_.receive_batch(received_);
    const std::size_t count = received ? *received : 0;
    for (std::size_t i = 0; i < count; ++i) {
      auto message = robstride::decode_reply(received_[i], host_, bus_motors_);
      if (!message) {
        ++unexpected_frames_;
        continue;
      }
      apply(*message, now);
    }
    if (!bus_.last_batch_full()) break;
  }
  for (int i = 0; i < 3; ++i) {
    if (sent_[i]) control::record_reply(motors_[i], answered_[i]);
    answered_[i] = false;
  }
}

void ControlLoop::apply(const robstride::Message& message, MonotonicTime now) {
  const robstride::MotorId id = robstride::motor_of(message);
  int index = -1;
  for (int i = 0; i < 3; ++i) {
    if (bus_motors_[i].id == id) index = i;
  }
  if (index < 0) {
    ++unexpected_frames_;
    return;
  }
  control::MotorObservation& m = motors_[index];
  std::visit(Overloaded{
                 [&](const robstride::Feedback& fb) {
                   m.seen = true;
                   m.last_feedback = now;
                   m.mode = fb.mode;
                   m.status_faults = fb.faults;
                   if (const auto position = turns_[index].update(fb.position, now)) {
                     m.position = *position;  // multi-turn; a lost turn keeps the last known
                   } else {
                     m.position_doubt = position.error();
                   }
                   m.velocity = fb.velocity;
                   m.torque = fb.torque;
                   m.temperature = fb.temperature;
                   velocity_scales_[index].observe(to_seconds(now), m.position, fb.velocity);
                   answered_[index] = true;
                 },
                 [&](const robstride::FaultReport& report) { m.fault_word = report.faults; },
                 [&](const auto&) { ++unexpected_frames_; },
             },
             message);
}

control::BusHealth ControlLoop::bus_health() const noexcept {
  if (bus_.state() == can::BusState::interface_down) return control::BusHealth::interface_lost;
  if (bus_.state() == can::BusState::bus_off) return control::BusHealth::bus_off;
  return control::BusHealth::ok;
}

void ControlLoop::measure() {
  for (const auto& m : motors_) {
    if (!m.seen) {
      measured_ok_ = false;
      return;
    }
  }
  measured_ok_ =
      controller_
          .measure(Eigen::Vector3d(motors_[0].position, motors_[1].position, motors_[2].position))
          .has_value();
}

void ControlLoop::answer(const control::Answer& a) {
  RequestResult result;
  result.sequence = a.sequence;
  result.verdict = a.verdict;
  result.state = a.state;
  result.has_cause = a.cause.has_value();
  if (a.cause) result.cause = *a.cause;
  channels_.requests.answer(result);
}

void ControlLoop::take_decision(const control::Decision& decision, MonotonicTime now) {
  if (decision.forget_fault_words) {
    for (auto& m : motors_) m.fault_word = 0;
  }
  if (decision.entered_enabling) {
    enable_sequence_ = channels_.setpoints.read_or(setpoint_).sequence;
    last_command_.reset();
    // The supervisor accepted the enable on a valid measurement, so there is one to start from;
    // were there not, nothing may move.
    if (!controller_.start_from_measured() && supervisor_.command_failed(-1, now) && recorder_) {
      recorder_->request_dump();
    }
    hold_ = controller_.shaped_pose();
    target_ = hold_;
  }
  if (decision.state == control::DaemonState::ready) last_command_.reset();
  if (decision.start_ramp) target_ = controller_.stopping_pose();
  if (decision.fault_latched && recorder_) recorder_->request_dump();
  if (decision.answer) answer(*decision.answer);
}

void ControlLoop::read_setpoint(MonotonicTime now) {
  setpoint_ = channels_.setpoints.read_or(setpoint_);
  setpoint_stale_ = setpoint_.sequence == 0 || now - setpoint_.stamp > stale_;
  if (supervisor_.state() != control::DaemonState::enabled) return;
  // Only setpoints that arrived after the enable move the wrist; a stale one is held (its pose
  // stays the target), which is not a fault.
  if (setpoint_.sequence > enable_sequence_) {
    const Eigen::Vector3d rpy(setpoint_.rpy[0], setpoint_.rpy[1], setpoint_.rpy[2]);
    if (auto clamped = control::clamp_setpoint(controller_.workspace(), rpy))
      target_ = clamped->rpy;
  }
}

void ControlLoop::follow_trajectory(MonotonicTime now) {
  TrajectoryExchange& exchange = channels_.trajectories;
  const bool enabled = supervisor_.state() == control::DaemonState::enabled;
  while (control::Trajectory* plan = exchange.take()) {
    if (!enabled || setpoint_.sequence > plan->order()) {
      exchange.release(plan);  // refused while not enabled, or ended by a newer setpoint
      continue;
    }
    // It replaces, from its start on, every waiting one that would start at or after it.
    while (waiting_count_ > 0 && waiting_[waiting_count_ - 1]->start() >= plan->start()) {
      exchange.release(waiting_[--waiting_count_]);
    }
    waiting_[waiting_count_++] = plan;
  }
  target_rate_.setZero();
  reference_now_.reset();
  if (!enabled) {
    drop_trajectories();
    return;
  }
  // A setpoint ends every trajectory sent before it.
  if (trajectory_ && setpoint_.sequence > trajectory_->order()) {
    exchange.release(trajectory_);
    trajectory_ = nullptr;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < waiting_count_; ++i) {
    if (setpoint_.sequence > waiting_[i]->order()) {
      exchange.release(waiting_[i]);
    } else {
      waiting_[kept++] = waiting_[i];
    }
  }
  waiting_count_ = kept;

  // The command sent now acts over the next period and is seen a period later: the trajectory is
  // followed one period ahead (docs/trajectories.md, "The delay model").
  const MonotonicTime ahead = now + period_;
  std::optional<control::TrajectorySample> before;
  if (trajectory_) before = trajectory_->sample(now);
  while (waiting_count_ > 0 && waiting_[0]->start() <= ahead) {
    control::Trajectory* next = waiting_[0];
    std::copy(waiting_.begin() + 1, waiting_.begin() + waiting_count_, waiting_.begin());
    --waiting_count_;
    // The reference followed so far, or where the command is, is where the new one takes over.
    control::TrajectorySample from{controller_.shaped_pose(), controller_.shaped_rate()};
    if (trajectory_) {
      if (const auto followed = trajectory_->sample(ahead)) from = *followed;
      exchange.release(trajectory_);
    }
    next->join_from(ahead, from);
    trajectory_ = next;
  }
  if (!trajectory_) return;
  if (const auto reference = trajectory_->sample(ahead)) {
    target_ = reference->rpy;
    target_rate_ = reference->rate;
  }
  const auto reference = trajectory_->sample(now);
  if (reference) {
    reference_now_ = reference->rpy;
  } else if (before) {
    reference_now_ = before->rpy;  // the cycle of a take-over: the old one still rules now
  }
}

void ControlLoop::drop_trajectories() {
  if (trajectory_) channels_.trajectories.release(trajectory_);
  trajectory_ = nullptr;
  for (std::size_t i = 0; i < waiting_count_; ++i) channels_.trajectories.release(waiting_[i]);
  waiting_count_ = 0;
}

void ControlLoop::write(control::Drive drive, double dt, MonotonicTime now) {
  const control::Drive encoded = encode(drive, dt, now);
  const auto sent = bus_.send_batch(frames_);
  const std::size_t count = sent ? *sent : 0;
  for (std::size_t i = 0; i < 3; ++i) sent_[i] = i < count;
  if (encoded == control::Drive::hold || encoded == control::Drive::track ||
      encoded == control::Drive::ramp) {
    controller_.sent(sent_);  // those positions are on the bus now: the next step's mixes
  }
  supervisor_.sent(encoded, static_cast<int>(count));
}

control::Drive ControlLoop::encode(control::Drive drive, double dt, MonotonicTime now) {
  using control::Drive;
  switch (drive) {
    case Drive::stop:
    case Drive::stop_clearing:
      encode_stop(drive == Drive::stop_clearing);
      return drive;
    case Drive::operation_mode:
      encode_operation_mode();
      return drive;
    case Drive::enable:
      encode_enable();
      return drive;
    case Drive::hold:
      if (encode_command(hold_, Eigen::Vector3d::Zero(), dt, now)) return drive;
      break;
    case Drive::track:
      if (encode_command(target_, target_rate_, dt, now)) return drive;
      break;
    case Drive::damp:
      encode_operation(controller_.damping_command());
      return drive;
    case Drive::ramp: {
      const auto c = controller_.step(target_, dt);
      if (c && !controller_.at_rest()) {
        last_command_ = *c;
        encode_operation(c->motors);
        return drive;
      }
      supervisor_.ramp_ended();
      break;
    }
  }
  encode_stop(false);
  return Drive::stop;
}

bool ControlLoop::encode_command(const Eigen::Vector3d& target, const Eigen::Vector3d& target_rate,
                                 double dt, MonotonicTime now) {
  auto c = controller_.step(target, target_rate, dt);
  lagging_ = controller_.lag() > control::kLaggingTolerance;
  if (!c) {
    // Nothing unguarded is ever sent: this cycle sends stop frames instead.
    if (supervisor_.command_failed(c.error().motor, now) && recorder_) recorder_->request_dump();
    return false;
  }
  last_command_ = *c;
  encode_operation(c->motors);
  return true;
}

void ControlLoop::encode_operation(const std::array<robstride::OperationCommand, 3>& commands) {
  for (int i = 0; i < 3; ++i) {
    auto encoded =
        robstride::encode_operation_control(bus_motors_[i].id, commands[i], bus_motors_[i].ranges);
    frames_[i] = encoded ? encoded->frame : robstride::encode_stop(host_, bus_motors_[i].id);
  }
}

void ControlLoop::encode_stop(bool clear_fault) {
  for (int i = 0; i < 3; ++i)
    frames_[i] = robstride::encode_stop(host_, bus_motors_[i].id, clear_fault);
}

void ControlLoop::encode_operation_mode() {
  for (int i = 0; i < 3; ++i) {
    const auto write =
        robstride::encode_write_param(host_, bus_motors_[i].id, robstride::param::run_mode,
                                      robstride::ParamValue{std::uint8_t{0}});
    frames_[i] = write ? *write : robstride::encode_stop(host_, bus_motors_[i].id);
  }
}

void ControlLoop::encode_enable() {
  for (int i = 0; i < 3; ++i) frames_[i] = robstride::encode_enable(host_, bus_motors_[i].id);
}

void ControlLoop::publish(MonotonicTime now, nanoseconds period) {
  StatusRecord& s = status_;
  s = StatusRecord{};
  s.stamp = now;
  const control::DaemonState state = supervisor_.state();
  s.state = state;
  s.fault_latched = supervisor_.latch().latched();
  if (supervisor_.latch().reason()) s.fault = *supervisor_.latch().reason();
  const auto& measured = controller_.measured();
  s.measured_valid = measured_ok_;
  if (measured) {
    s.rpy_meas = to_array(measured->fk.rpy);
    s.theta_meas = to_array(measured->theta);
  }
  const bool commanding = last_command_ && (state == control::DaemonState::enabled ||
                                            state == control::DaemonState::enabling ||
                                            state == control::DaemonState::stopping);
  s.rpy_cmd = commanding ? to_array(last_command_->rpy) : s.rpy_meas;
  s.rpy_target = state != control::DaemonState::enabled ? s.rpy_cmd
                 : reference_now_                       ? to_array(*reference_now_)
                                                        : to_array(target_);
  s.rpy_goal = to_array(target_);
  s.rpy_setpoint = setpoint_.rpy;
  s.setpoint_seen = setpoint_.sequence != 0;
  s.setpoint_stale = setpoint_stale_ && trajectory_ == nullptr;
  if (const control::Trajectory* shown = trajectory_          ? trajectory_
                                         : waiting_count_ > 0 ? waiting_[0]
                                                              : nullptr) {
    s.trajectory.present = true;
    s.trajectory.started = shown == trajectory_;
    s.trajectory.t0 = shown->t0();
    s.trajectory.t_end = shown->t_end();
    s.trajectory.points = shown->points();
    s.trajectory.lagging = shown == trajectory_ && lagging_;
  }
  s.setpoint_age_ms = s.setpoint_seen ? milliseconds_between(setpoint_.stamp, now) : -1.0;
  for (int i = 0; i < 3; ++i) {
    const control::MotorObservation& m = motors_[i];
    MotorRecord& out = s.motors[i];
    out.id = bus_motors_[i].id;
    out.seen = m.seen;
    out.mode = m.mode;
    out.status_faults = m.status_faults;
    out.fault_word = m.fault_word;
    out.position = m.position;
    out.velocity = m.velocity;
    out.torque = m.torque;
    out.temperature = m.temperature;
    out.age_ms = m.seen ? milliseconds_between(m.last_feedback, now) : -1.0;
    out.reply_misses = m.total_misses;
    out.velocity_scale_known = velocity_scales_[i].known();
    out.velocity_scale = velocity_scales_[i].ratio();
    out.velocity_scale_off = velocity_scales_[i].persistently_off();
    if (last_command_) {
      out.cmd_position = last_command_->motors[i].position;
      out.cmd_velocity = last_command_->motors[i].velocity;
    }
    s.bus.reply_misses += m.total_misses;
  }
  if (cycles_ % 64 == 1) period_summary_ = period_stats_.summary();
  s.loop.rate_hz = config_.loop.rate_hz;
  s.loop.cycles = cycles_;
  s.loop.overruns = overruns_;
  s.loop.skipped_deadlines = skipped_;
  s.loop.stalls = stalls_;
  s.loop.longest_stall_ms = std::chrono::duration<double, std::milli>(longest_stall_).count();
  s.loop.period_mean_us = period_summary_.mean_us;
  s.loop.period_p99_us = period_summary_.p99_us;
  s.loop.period_max_us = period_summary_.max_us;
  s.loop.wake_late_max_us = std::chrono::duration<double, std::micro>(wake_late_max_).count();
  s.loop.period = period;
  s.loop.wake_late = wake_late_;
  s.bus.state = bus_.state();
  const auto& counters = bus_.counters();
  s.bus.tx = counters.tx;
  s.bus.rx = counters.rx;
  s.bus.tx_dropped = counters.tx_dropped;
  s.bus.error_frames = counters.error_frames;
  s.bus.unexpected_frames = unexpected_frames_;
  channels_.snapshot.store(s);
}

void ControlLoop::record() noexcept {
  if (recorder_) recorder_->record(status_);
}

void ControlLoop::run() {
  rt::DeadlineSchedule schedule(period_, rt::now());
  std::optional<MonotonicTime> previous_wake;
  while (!finished()) {
    rt::sleep_until(schedule.current_deadline());
    // The cycle's one clock read: its time, the wake-up latency, and whether the loop woke after
    // the next deadline already (an overrun: the schedule skips to the grid point ahead).
    const MonotonicTime wake = rt::now();
    wake_late_ = wake - schedule.current_deadline();
    wake_late_max_ = std::max(wake_late_max_, wake_late_);
    if (previous_wake) period_stats_.record(wake - *previous_wake);
    previous_wake = wake;
    schedule.next_deadline(wake);
    overruns_ = schedule.overruns();
    skipped_ = schedule.skipped_deadlines();
    cycle(wake);
  }
}

}  // namespace bytewrist::loop
