#include "bytewrist/loop/control_loop.hpp"

#include <algorithm>
#include <cmath>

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
      enable_timeout_(from_seconds(config.timeouts.startup)) {
  for (int i = 0; i < 3; ++i) {
    bus_motors_[i].id = static_cast<robstride::MotorId>(config.motors[i].id);
    bus_motors_[i].ranges = *robstride::find_model(config.motors[i].model);
  }
  limits_.feedback_timeout = from_seconds(config.timeouts.feedback);
  // In a row: as many cycles as the feedback timeout spans (at least 3); in the window of the last
  // 64 commands: more than half (losing most replies; an occasional stall of a slow host is not).
  limits_.max_misses_in_a_row = std::max<std::uint32_t>(
      3, static_cast<std::uint32_t>(config.timeouts.feedback * config.loop.rate_hz));
  limits_.max_recent_misses = 32;
}

void ControlLoop::begin(MonotonicTime now) {
  state_ = control::DaemonState::ready;
  measured_ok_ = controller_.measured().has_value();
  if (measured_ok_) hold_ = controller_.measured()->fk.rpy;
  // Start-up has just heard every motor: that is their first feedback (and their positions, so the
  // first cycles measure the real pose, never zeros).
  for (int i = 0; i < 3; ++i) {
    motors_[i].seen = true;
    motors_[i].last_feedback = now;
    if (measured_ok_) motors_[i].position = controller_.measured()->motor[i];
  }
  last_cycle_ = now;
  setpoint_ = channels_.setpoints.read_or(setpoint_);
  publish(now, nanoseconds(0));
}

void ControlLoop::cycle(MonotonicTime now) {
  const nanoseconds period = cycles_ == 0 ? period_ : now - last_cycle_;
  // A stall is not a reason to take one big step: dt is bounded by four periods.
  const double dt =
      std::chrono::duration<double>(std::clamp(period, nanoseconds(0), 4 * period_)).count();
  last_cycle_ = now;
  ++cycles_;

  receive_replies(now);
  account_replies();
  measure();
  if (channels_.shutdown.load(std::memory_order_acquire) &&
      state_ != control::DaemonState::stopping) {
    was_enabled_ =
        state_ == control::DaemonState::enabled || state_ == control::DaemonState::enabling;
    state_ = control::DaemonState::stopping;
    stop_ramp_ = was_enabled_ && last_command_.has_value();
    if (stop_ramp_) target_ = controller_.stopping_pose();
    stop_deadline_ = now + kStopTimeout;
  }
  handle_request(now);
  check_faults(now);
  read_setpoint(now);
  act(now, dt);
  publish(now, period);
  record();
}

void ControlLoop::receive_replies(MonotonicTime now) {
  const MonotonicTime past{};  // a deadline in the past: poll once per frame
  for (int budget = 64; budget > 0; --budget) {
    auto received = bus_.receive(past);
    if (!received) {
      if (received.error() == can::ReceiveError::interface_down) interface_lost_ = true;
      break;
    }
    interface_lost_ = false;
    auto message = robstride::decode_reply(received->frame, host_, bus_motors_);
    if (!message) {
      ++unexpected_frames_;
      continue;
    }
    apply(*message, now);
  }
  if (bus_.state() != can::BusState::interface_down) interface_lost_ = false;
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
                   m.position = fb.position;
                   m.velocity = fb.velocity;
                   m.torque = fb.torque;
                   m.temperature = fb.temperature;
                   answered_[index] = true;
                 },
                 [&](const robstride::FaultReport& report) { m.fault_word = report.faults; },
                 [&](const auto&) { ++unexpected_frames_; },
             },
             message);
}

void ControlLoop::await_replies(MonotonicTime deadline) {
  for (int budget = 64; budget > 0; --budget) {
    bool waiting = false;
    for (int i = 0; i < 3; ++i) waiting = waiting || (outstanding_[i] > 0 && !answered_[i]);
    if (!waiting) return;
    auto received = bus_.receive(deadline);
    if (!received) return;  // the deadline came (or the interface went: the next cycle sees it)
    auto message = robstride::decode_reply(received->frame, host_, bus_motors_);
    if (!message) {
      ++unexpected_frames_;
      continue;
    }
    apply(*message, rt::now());
  }
}

void ControlLoop::account_replies() {
  for (int i = 0; i < 3; ++i) {
    if (outstanding_[i] > 0) {
      control::record_reply(motors_[i], answered_[i]);
      outstanding_[i] =
          answered_[i] || outstanding_[i] >= kReplyExpiryCycles ? 0 : outstanding_[i] + 1;
    }
    answered_[i] = false;
  }
}

control::BusHealth ControlLoop::bus_health() const noexcept {
  if (interface_lost_ || bus_.state() == can::BusState::interface_down) {
    return control::BusHealth::interface_lost;
  }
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
  auto pose = controller_.measure(
      Eigen::Vector3d(motors_[0].position, motors_[1].position, motors_[2].position));
  measured_ok_ = pose.has_value();
  if (pose) {
    measure_error_.reset();
  } else {
    measure_error_ = pose.error();
  }
}

void ControlLoop::answer(std::uint64_t sequence, control::Verdict verdict,
                         const std::optional<control::FaultReason>& cause) {
  RequestResult result;
  result.sequence = sequence;
  result.verdict = verdict;
  result.state = state_;
  result.has_cause = cause.has_value();
  if (cause) result.cause = *cause;
  channels_.requests.answer(result);
}

void ControlLoop::handle_request(MonotonicTime now) {
  if (clearing_cycles_ > 0 && --clearing_cycles_ == 0) finish_clearing(now);
  control::Request request = control::Request::none;
  std::uint64_t sequence = 0;
  if (!channels_.requests.take(request, sequence)) return;
  control::Verdict verdict = control::judge(state_, request);
  if (verdict != control::Verdict::accepted) {
    answer(sequence, verdict, std::nullopt);
    return;
  }
  switch (request) {
    case control::Request::enable:
      if (!measured_ok_ || !controller_.start_from_measured()) {
        answer(sequence, control::Verdict::refused,
               control::FaultReason{control::FaultKind::kinematic_inconsistency, -1, 0, now});
        return;
      }
      state_ = control::DaemonState::enabling;
      enable_started_ = now;
      enable_sent_ = {false, false, false};
      enable_sequence_ = channels_.setpoints.read_or(setpoint_).sequence;
      hold_ = controller_.shaped_pose();
      target_ = hold_;
      last_command_.reset();
      break;
    case control::Request::disable:
      state_ = control::DaemonState::ready;
      last_command_.reset();
      break;
    case control::Request::clear_fault:
      // Clear the drives' own latches first; judge the cause once their replies are in.
      clearing_cycles_ = kClearCycles;
      clearing_sequence_ = sequence;
      for (auto& m : motors_) m.fault_word = 0;
      return;  // answered by finish_clearing()
    default:
      break;
  }
  answer(sequence, control::Verdict::accepted, std::nullopt);
}

void ControlLoop::finish_clearing(MonotonicTime now) {
  std::optional<control::FaultReason> still =
      control::check_motors(motors_, bus_health(), limits_, now);
  if (!still && !measured_ok_)
    still = control::FaultReason{control::FaultKind::kinematic_inconsistency, -1, 0, now};
  if (state_ == control::DaemonState::fault && latch_.clear(still)) {
    state_ = control::DaemonState::ready;
    last_command_.reset();
    answer(clearing_sequence_, control::Verdict::accepted, std::nullopt);
  } else {
    answer(clearing_sequence_, control::Verdict::refused, still);
  }
}

void ControlLoop::latch(const control::FaultReason& reason, MonotonicTime now) {
  if (!latch_.latch(reason)) return;
  const bool moving =
      state_ == control::DaemonState::enabled || state_ == control::DaemonState::enabling;
  damping_until_ = moving && last_command_ ? now + kDamping : now;
  state_ = control::DaemonState::fault;
  clearing_cycles_ = 0;
  if (recorder_) recorder_->request_dump();
}

void ControlLoop::check_faults(MonotonicTime now) {
  if (state_ == control::DaemonState::starting || state_ == control::DaemonState::stopping ||
      state_ == control::DaemonState::fault) {
    return;
  }
  if (auto fault = control::check_motors(motors_, bus_health(), limits_, now)) {
    latch(*fault, now);
    return;
  }
  if (state_ == control::DaemonState::enabled) {
    if (auto fault = control::check_run_mode(motors_, now)) {
      latch(*fault, now);
      return;
    }
  }
  if ((state_ == control::DaemonState::enabled || state_ == control::DaemonState::enabling) &&
      !measured_ok_) {
    latch(control::FaultReason{control::FaultKind::kinematic_inconsistency, -1, 0, now}, now);
    return;
  }
  if (state_ == control::DaemonState::enabling) {
    bool all_run = true;
    for (const auto& m : motors_) all_run = all_run && m.mode == robstride::MotorMode::run;
    if (all_run && enable_sent_[0] && enable_sent_[1] && enable_sent_[2]) {
      state_ = control::DaemonState::enabled;
    } else if (now - enable_started_ > enable_timeout_) {
      int laggard = -1;
      for (int i = 0; i < 3 && laggard < 0; ++i) {
        if (motors_[i].mode != robstride::MotorMode::run) laggard = i;
      }
      latch(control::FaultReason{control::FaultKind::enable_failed, laggard, 0, now}, now);
    }
  }
}

void ControlLoop::read_setpoint(MonotonicTime now) {
  setpoint_ = channels_.setpoints.read_or(setpoint_);
  setpoint_stale_ = setpoint_.sequence == 0 || now - setpoint_.stamp > stale_;
  if (state_ != control::DaemonState::enabled) return;
  // Only setpoints that arrived after the enable move the wrist; a stale one is held (its pose
  // stays the target), which is not a fault.
  if (setpoint_.sequence > enable_sequence_) {
    const Eigen::Vector3d rpy(setpoint_.rpy[0], setpoint_.rpy[1], setpoint_.rpy[2]);
    if (auto clamped = control::clamp_setpoint(controller_.workspace(), rpy))
      target_ = clamped->rpy;
  }
}

void ControlLoop::act(MonotonicTime now, double dt) {
  switch (state_) {
    case control::DaemonState::starting:
    case control::DaemonState::ready:
      send_stop(false);
      break;
    case control::DaemonState::enabling:
      if (!(enable_sent_[0] && enable_sent_[1] && enable_sent_[2])) {
        send_enable();
      } else {
        command(hold_, dt, now);
      }
      break;
    case control::DaemonState::enabled:
      command(target_, dt, now);
      break;
    case control::DaemonState::fault:
      if (now < damping_until_) {
        send_operation(controller_.damping_command());
      } else {
        send_stop(clearing_cycles_ == kClearCycles);
      }
      break;
    case control::DaemonState::stopping:
      if (stop_ramp_) {
        const auto c = controller_.step(target_, dt);
        if (c && !controller_.at_rest()) {
          send_operation(c->motors);
          break;
        }
        stop_ramp_ = false;
      }
      send_stop(false);
      {
        bool all_reset = true;
        for (const auto& m : motors_) all_reset = all_reset && m.mode != robstride::MotorMode::run;
        // Confirmation needs a reply to a stop frame: wait for one cycle of replies at least.
        if (all_reset && cycles_since_stop_ >= 2) {
          finished_ = true;
          stopped_cleanly_ = true;
        } else if (now > stop_deadline_) {
          finished_ = true;
        }
        ++cycles_since_stop_;
      }
      break;
  }
}

void ControlLoop::command(const Eigen::Vector3d& target, double dt, MonotonicTime now) {
  auto c = controller_.step(target, dt);
  if (!c) {
    // Nothing unguarded is ever sent: this cycle sends no operation frame at all.
    latch(control::FaultReason{control::FaultKind::command_guard, c.error().motor, 0, now}, now);
    send_stop(false);
    return;
  }
  last_command_ = *c;
  send_operation(c->motors);
}

void ControlLoop::send(int motor, const CanFrame& frame, bool always) {
  if (outstanding_[motor] > 0 && !always) return;  // still waiting for its reply
  const auto sent = bus_.send(frame);
  if (sent) outstanding_[motor] = 1;
  if (!sent && sent.error() == can::SendError::interface_down) interface_lost_ = true;
}

void ControlLoop::send_operation(const std::array<robstride::OperationCommand, 3>& commands) {
  for (int i = 0; i < 3; ++i) {
    auto encoded =
        robstride::encode_operation_control(bus_motors_[i].id, commands[i], bus_motors_[i].ranges);
    if (encoded) {
      send(i, encoded->frame);
    } else {
      send(i, robstride::encode_stop(host_, bus_motors_[i].id));
    }
  }
}

void ControlLoop::send_stop(bool clear_fault) {
  for (int i = 0; i < 3; ++i)
    send(i, robstride::encode_stop(host_, bus_motors_[i].id, clear_fault));
}

void ControlLoop::send_enable() {
  for (int i = 0; i < 3; ++i) {
    if (enable_sent_[i]) continue;
    send(i, robstride::encode_enable(host_, bus_motors_[i].id), true);
    enable_sent_[i] = outstanding_[i] > 0;
  }
}

void ControlLoop::publish(MonotonicTime now, nanoseconds period) {
  StatusRecord& s = status_;
  s = StatusRecord{};
  s.stamp = now;
  s.state = state_;
  s.fault_latched = latch_.latched();
  if (latch_.reason()) s.fault = *latch_.reason();
  const auto& measured = controller_.measured();
  s.measured_valid = measured_ok_;
  if (measured) {
    s.rpy_meas = to_array(measured->fk.rpy);
    s.theta_meas = to_array(measured->theta);
  }
  const bool commanding = last_command_ && (state_ == control::DaemonState::enabled ||
                                            state_ == control::DaemonState::enabling ||
                                            state_ == control::DaemonState::stopping);
  s.rpy_cmd = commanding ? to_array(last_command_->rpy) : s.rpy_meas;
  s.rpy_target = state_ == control::DaemonState::enabled ? to_array(target_) : s.rpy_cmd;
  s.rpy_goal = to_array(target_);
  s.rpy_setpoint = setpoint_.rpy;
  s.setpoint_seen = setpoint_.sequence != 0;
  s.setpoint_stale = setpoint_stale_;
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
  while (!finished_) {
    const MonotonicTime wake = rt::now();
    wake_late_ = wake - schedule.current_deadline();
    wake_late_max_ = std::max(wake_late_max_, wake_late_);
    if (previous_wake) period_stats_.record(wake - *previous_wake);
    previous_wake = wake;
    cycle(wake);
    const MonotonicTime deadline = schedule.next_deadline(rt::now());
    overruns_ = schedule.overruns();
    skipped_ = schedule.skipped_deadlines();
    await_replies(deadline);
    rt::sleep_until(deadline);
  }
}

}  // namespace bytewrist::loop
