#include "bytewrist/loop/control_loop.hpp"

#include <algorithm>
#include <cmath>

#include "bytewrist/rt/clock.hpp"

namespace bytewrist::loop {

namespace {

std::int64_t seconds_to_ns(double seconds) {
  return static_cast<std::int64_t>(seconds * 1e9);
}

MonotonicTime as_time_point(std::int64_t ns) {
  return MonotonicTime(
      std::chrono::duration_cast<MonotonicClock::duration>(std::chrono::nanoseconds(ns)));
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
      period_ns_(static_cast<std::int64_t>(1e9 / config.loop.rate_hz)),
      stale_ns_(seconds_to_ns(config.timeouts.setpoint_stale)),
      enable_timeout_ns_(seconds_to_ns(config.timeouts.startup)) {
  for (int i = 0; i < 3; ++i) {
    bus_motors_[i].id = static_cast<robstride::MotorId>(config.motors[i].id);
    bus_motors_[i].ranges = *robstride::find_model(config.motors[i].model);
  }
  limits_.feedback_timeout_ns = seconds_to_ns(config.timeouts.feedback);
  // In a row: as many cycles as the feedback timeout spans (at least 3); in the window of the last
  // 64 commands: more than half (losing most replies; an occasional stall of a slow host is not).
  limits_.max_misses_in_a_row = std::max<std::uint32_t>(
      3, static_cast<std::uint32_t>(config.timeouts.feedback * config.loop.rate_hz));
  limits_.max_recent_misses = 32;
}

void ControlLoop::begin(std::int64_t now_ns) {
  state_ = control::DaemonState::ready;
  measured_ok_ = controller_.measured().has_value();
  if (measured_ok_) hold_ = controller_.measured()->fk.rpy;
  // Start-up has just heard every motor: that is their first feedback (and their positions, so the
  // first cycles measure the real pose, never zeros).
  for (int i = 0; i < 3; ++i) {
    motors_[i].seen = true;
    motors_[i].last_feedback_ns = now_ns;
    if (measured_ok_) motors_[i].position = controller_.measured()->motor[i];
  }
  last_cycle_ns_ = now_ns;
  setpoint_ = channels_.setpoints.read_or(setpoint_);
  publish(now_ns);
}

void ControlLoop::cycle(std::int64_t now_ns) {
  const std::int64_t period = cycles_ == 0 ? period_ns_ : now_ns - last_cycle_ns_;
  const double dt = static_cast<double>(std::clamp<std::int64_t>(period, 0, 4 * period_ns_)) / 1e9;
  last_cycle_ns_ = now_ns;
  ++cycles_;

  receive_replies(now_ns);
  account_replies();
  measure();
  if (channels_.shutdown.load(std::memory_order_acquire) &&
      state_ != control::DaemonState::stopping) {
    was_enabled_ =
        state_ == control::DaemonState::enabled || state_ == control::DaemonState::enabling;
    state_ = control::DaemonState::stopping;
    stop_ramp_ = was_enabled_ && last_command_.has_value();
    if (stop_ramp_) target_ = controller_.stopping_pose();
    stop_deadline_ns_ = now_ns + kStopTimeoutNs;
  }
  handle_request(now_ns);
  check_faults(now_ns);
  read_setpoint(now_ns);
  act(now_ns, dt);
  publish(now_ns);
  record(now_ns, period);
}

void ControlLoop::receive_replies(std::int64_t now_ns) {
  const auto past = as_time_point(0);  // a deadline in the past: poll once per frame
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
    apply(*message, now_ns);
  }
  if (bus_.state() != can::BusState::interface_down) interface_lost_ = false;
}

void ControlLoop::apply(const robstride::Message& message, std::int64_t now_ns) {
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
                   m.last_feedback_ns = now_ns;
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

void ControlLoop::await_replies(std::int64_t deadline_ns) {
  const auto deadline = as_time_point(deadline_ns);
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
    apply(*message, to_ns(rt::now()));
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

void ControlLoop::handle_request(std::int64_t now_ns) {
  if (clearing_cycles_ > 0 && --clearing_cycles_ == 0) finish_clearing(now_ns);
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
               control::FaultReason{control::FaultKind::kinematic_inconsistency, -1, 0, now_ns});
        return;
      }
      state_ = control::DaemonState::enabling;
      enable_started_ns_ = now_ns;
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

void ControlLoop::finish_clearing(std::int64_t now_ns) {
  std::optional<control::FaultReason> still =
      control::check_motors(motors_, bus_health(), limits_, now_ns);
  if (!still && !measured_ok_)
    still = control::FaultReason{control::FaultKind::kinematic_inconsistency, -1, 0, now_ns};
  if (state_ == control::DaemonState::fault && latch_.clear(still)) {
    state_ = control::DaemonState::ready;
    last_command_.reset();
    answer(clearing_sequence_, control::Verdict::accepted, std::nullopt);
  } else {
    answer(clearing_sequence_, control::Verdict::refused, still);
  }
}

void ControlLoop::latch(const control::FaultReason& reason, std::int64_t now_ns) {
  if (!latch_.latch(reason)) return;
  const bool moving =
      state_ == control::DaemonState::enabled || state_ == control::DaemonState::enabling;
  damping_until_ns_ = moving && last_command_ ? now_ns + kDampingNs : now_ns;
  state_ = control::DaemonState::fault;
  clearing_cycles_ = 0;
  if (recorder_) recorder_->request_dump();
}

void ControlLoop::check_faults(std::int64_t now_ns) {
  if (state_ == control::DaemonState::starting || state_ == control::DaemonState::stopping ||
      state_ == control::DaemonState::fault) {
    return;
  }
  if (auto fault = control::check_motors(motors_, bus_health(), limits_, now_ns)) {
    latch(*fault, now_ns);
    return;
  }
  if (state_ == control::DaemonState::enabled) {
    if (auto fault = control::check_run_mode(motors_, now_ns)) {
      latch(*fault, now_ns);
      return;
    }
  }
  if ((state_ == control::DaemonState::enabled || state_ == control::DaemonState::enabling) &&
      !measured_ok_) {
    latch(control::FaultReason{control::FaultKind::kinematic_inconsistency, -1, 0, now_ns}, now_ns);
    return;
  }
  if (state_ == control::DaemonState::enabling) {
    bool all_run = true;
    for (const auto& m : motors_) all_run = all_run && m.mode == robstride::MotorMode::run;
    if (all_run && enable_sent_[0] && enable_sent_[1] && enable_sent_[2]) {
      state_ = control::DaemonState::enabled;
    } else if (now_ns - enable_started_ns_ > enable_timeout_ns_) {
      int laggard = -1;
      for (int i = 0; i < 3 && laggard < 0; ++i) {
        if (motors_[i].mode != robstride::MotorMode::run) laggard = i;
      }
      latch(control::FaultReason{control::FaultKind::enable_failed, laggard, 0, now_ns}, now_ns);
    }
  }
}

void ControlLoop::read_setpoint(std::int64_t now_ns) {
  setpoint_ = channels_.setpoints.read_or(setpoint_);
  setpoint_stale_ = setpoint_.sequence == 0 || now_ns - setpoint_.stamp_ns > stale_ns_;
  if (state_ != control::DaemonState::enabled) return;
  // Only setpoints that arrived after the enable move the wrist; a stale one is held (its pose
  // stays the target), which is not a fault.
  if (setpoint_.sequence > enable_sequence_) {
    const Eigen::Vector3d rpy(setpoint_.rpy[0], setpoint_.rpy[1], setpoint_.rpy[2]);
    if (auto clamped = control::clamp_setpoint(controller_.workspace(), rpy))
      target_ = clamped->rpy;
  }
}

void ControlLoop::act(std::int64_t now_ns, double dt) {
  switch (state_) {
    case control::DaemonState::starting:
    case control::DaemonState::ready:
      send_stop(false);
      break;
    case control::DaemonState::enabling:
      if (!(enable_sent_[0] && enable_sent_[1] && enable_sent_[2])) {
        send_enable();
      } else {
        command(hold_, dt, now_ns);
      }
      break;
    case control::DaemonState::enabled:
      command(target_, dt, now_ns);
      break;
    case control::DaemonState::fault:
      if (now_ns < damping_until_ns_) {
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
        } else if (now_ns > stop_deadline_ns_) {
          finished_ = true;
        }
        ++cycles_since_stop_;
      }
      break;
  }
}

void ControlLoop::command(const Eigen::Vector3d& target, double dt, std::int64_t now_ns) {
  auto c = controller_.step(target, dt);
  if (!c) {
    // Nothing unguarded is ever sent: this cycle sends no operation frame at all.
    latch(control::FaultReason{control::FaultKind::command_guard, c.error().motor, 0, now_ns},
          now_ns);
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

void ControlLoop::publish(std::int64_t now_ns) {
  LoopSnapshot s;
  s.stamp_ns = now_ns;
  s.heartbeat = cycles_;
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
  s.setpoint_seen = setpoint_.sequence != 0;
  s.setpoint_stale = setpoint_stale_;
  s.setpoint_age_ms =
      s.setpoint_seen ? static_cast<double>(now_ns - setpoint_.stamp_ns) / 1e6 : -1.0;
  for (int i = 0; i < 3; ++i) {
    const control::MotorObservation& m = motors_[i];
    MotorSnapshot& out = s.motors[i];
    out.id = bus_motors_[i].id;
    out.seen = m.seen;
    out.mode = m.mode;
    out.status_faults = m.status_faults;
    out.fault_word = m.fault_word;
    out.position = m.position;
    out.velocity = m.velocity;
    out.torque = m.torque;
    out.temperature = m.temperature;
    out.age_ms = m.seen ? static_cast<double>(now_ns - m.last_feedback_ns) / 1e6 : -1.0;
    out.reply_misses = m.total_misses;
  }
  if (cycles_ % 64 == 1) period_summary_ = period_stats_.summary();
  s.loop.rate_hz = config_.loop.rate_hz;
  s.loop.cycles = cycles_;
  s.loop.overruns = overruns_;
  s.loop.skipped_deadlines = skipped_;
  s.loop.period_mean_us = period_summary_.mean_us;
  s.loop.period_p99_us = period_summary_.p99_us;
  s.loop.period_max_us = period_summary_.max_us;
  s.loop.wake_late_max_us = static_cast<double>(wake_late_max_ns_) / 1e3;
  s.bus_state = static_cast<std::uint8_t>(bus_.state());
  const auto& counters = bus_.counters();
  s.tx = counters.tx;
  s.rx = counters.rx;
  s.tx_dropped = counters.tx_dropped;
  s.error_frames = counters.error_frames;
  s.unexpected_frames = unexpected_frames_;
  channels_.snapshot.store(s);
}

void ControlLoop::record(std::int64_t now_ns, std::int64_t period_ns) {
  if (!recorder_) return;
  RecorderSample r;
  r.t_ns = now_ns;
  r.period_ns = period_ns;
  r.wake_late_ns = wake_late_ns_;
  r.state = static_cast<std::uint8_t>(state_);
  r.setpoint = setpoint_.rpy;
  r.target = to_array(target_);
  if (last_command_) {
    r.rpy_cmd = to_array(last_command_->rpy);
    for (int i = 0; i < 3; ++i) {
      r.cmd_position[i] = last_command_->motors[i].position;
      r.cmd_velocity[i] = last_command_->motors[i].velocity;
    }
  }
  if (controller_.measured()) r.rpy_meas = to_array(controller_.measured()->fk.rpy);
  for (int i = 0; i < 3; ++i) {
    r.position[i] = motors_[i].position;
    r.velocity[i] = motors_[i].velocity;
    r.torque[i] = motors_[i].torque;
    r.mode[i] = static_cast<std::uint8_t>(motors_[i].mode);
    r.faults[i] = motors_[i].status_faults;
  }
  recorder_->record(r);
}

void ControlLoop::run() {
  rt::DeadlineSchedule schedule(period_ns_, to_ns(rt::now()));
  std::int64_t previous_wake = 0;
  while (!finished_) {
    const std::int64_t wake = to_ns(rt::now());
    wake_late_ns_ = wake - schedule.current_deadline();
    wake_late_max_ns_ = std::max(wake_late_max_ns_, wake_late_ns_);
    if (previous_wake != 0) period_stats_.record(wake - previous_wake);
    previous_wake = wake;
    cycle(wake);
    const std::int64_t deadline = schedule.next_deadline(to_ns(rt::now()));
    overruns_ = schedule.overruns();
    skipped_ = schedule.skipped_deadlines();
    await_replies(deadline);
    rt::sleep_until(from_ns(deadline));
  }
}

}  // namespace bytewrist::loop
