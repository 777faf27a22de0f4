#include "bytewrist/control/supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace bytewrist::control {

namespace {

bool any_in(const MotorObservations& motors, robstride::MotorMode mode) {
  for (const auto& m : motors) {
    if (m.mode == mode) return true;
  }
  return false;
}

FaultReason inconsistent(MonotonicTime now) {
  return FaultReason{FaultKind::kinematic_inconsistency, -1, 0, now};
}

}  // namespace

std::string_view to_string(Drive drive) {
  switch (drive) {
    case Drive::stop:
      return "stop";
    case Drive::stop_clearing:
      return "stop_clearing";
    case Drive::configure:
      return "configure";
    case Drive::probe:
      return "probe";
    case Drive::enable:
      return "enable";
    case Drive::hold:
      return "hold";
    case Drive::follow:
      return "follow";
    case Drive::damp:
      return "damp";
    case Drive::ramp:
      return "ramp";
  }
  return "unknown";
}

void Supervisor::begin() noexcept {
  if (state_ == DaemonState::starting) state_ = DaemonState::ready;
}

Answer Supervisor::answer(std::uint64_t sequence, Verdict verdict,
                          std::optional<FaultReason> cause) const noexcept {
  return Answer{sequence, verdict, state_, cause};
}

Decision Supervisor::cycle(const CycleInputs& in) noexcept {
  Decision out;
  check_own_stall(in, out);
  if (clearing_cycles_ > 0 && --clearing_cycles_ == 0) out.answer = finish_clearing(in);
  if (in.shutdown) take(PendingRequest{Request::shutdown, 0}, in, out);
  if (in.request) {
    if (auto answered = take(*in.request, in, out)) out.answer = answered;
  }
  check_restarts(in, out);
  check_faults(in, out);
  check_temperatures(in, out);
  note_known_positions(in);
  out.drive = choose_drive(in);
  if (out.drive == Drive::configure) {
    out.setup_step = setup_step_ < kSetupWrites
                         ? setup_step_
                         : kSetupWrites + (setup_step_ - kSetupWrites) % kSetupWrites;
  }
  const Decision standing_now = standing();
  out.state = standing_now.state;
  out.follows_requests = standing_now.follows_requests;
  out.shows_command = standing_now.shows_command;
  out.idle = standing_now.idle;
  return out;
}

Decision Supervisor::standing() const noexcept {
  Decision out;
  out.state = state_;
  out.follows_requests = state_ == DaemonState::enabled;
  out.shows_command = may_move(state_) || state_ == DaemonState::stopping;
  out.idle = state_ == DaemonState::starting || state_ == DaemonState::ready;
  return out;
}

std::optional<Answer> Supervisor::take(const PendingRequest& pending, const CycleInputs& in,
                                       Decision& out) noexcept {
  const Verdict verdict = judge(state_, pending.request);
  if (verdict != Verdict::accepted) return answer(pending.sequence, verdict);
  switch (pending.request) {
    case Request::enable:
      if (!in.measured_ok) return answer(pending.sequence, Verdict::refused, inconsistent(in.now));
      if (last_foreign_ && in.now - last_foreign_->at < kForeignQuiet) {
        return answer(pending.sequence, Verdict::refused, last_foreign_);
      }
      if (auto doubt = zero_doubt(in)) return answer(pending.sequence, Verdict::refused, doubt);
      if (auto hot = check_hot(*in.motors, limits_.temperature_fault, in.now)) {
        return answer(pending.sequence, Verdict::refused, hot);
      }
      state_ = DaemonState::enabling;
      enable_started_ = in.now;
      setup_step_ = 0;
      enable_sent_ = false;
      commanded_ = false;
      out.entered_enabling = true;
      break;
    case Request::disable:
      if (commanded_) {
        // Moving: come to rest within the acceleration limit, then damp, then stop.
        state_ = DaemonState::disabling;
        ramping_ = true;
        out.start_ramp = true;
        stop_deadline_ = in.now + timing_.stop_timeout;
        break;
      }
      state_ = DaemonState::ready;  // nothing was commanded yet: nothing moves
      break;
    case Request::stop:
      state_ = DaemonState::ready;
      commanded_ = false;
      ramping_ = false;
      break;
    case Request::clear_fault:
      // The drives' own latches are cleared first (stop frames with the clear flag); the cause
      // is judged once their replies are in, and the request answered then.
      clearing_cycles_ = timing_.clear_cycles;
      clearing_sequence_ = pending.sequence;
      out.forget_fault_words = true;
      return std::nullopt;
    case Request::shutdown:
      enter_stopping(in.now, out);
      break;
    case Request::set:
    case Request::trajectory:
      break;  // through their own hand-overs, judged by the socket side
  }
  return answer(pending.sequence, Verdict::accepted);
}

void Supervisor::check_own_stall(const CycleInputs& in, Decision& out) noexcept {
  // A stall past the motors' canTimeout, while they could be running (enabled, or enabling with
  // the enable frames out), has stopped them (they will say left_run_mode next): named for what
  // it is, first, against the state the cycle began in.
  const bool running = state_ == DaemonState::enabled || state_ == DaemonState::disabling ||
                       (state_ == DaemonState::enabling && enable_sent_);
  if (!running || timing_.motor_can_timeout <= std::chrono::nanoseconds(0) ||
      in.own_stall < timing_.motor_can_timeout) {
    return;
  }
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(in.own_stall).count();
  latch(FaultReason{FaultKind::loop_stalled, -1, static_cast<std::uint32_t>(ms), in.now}, in.now,
        &out);
}

void Supervisor::enter_stopping(MonotonicTime now, Decision& out) noexcept {
  ramping_ = may_move(state_) && commanded_;
  out.start_ramp = ramping_;
  state_ = DaemonState::stopping;
  stop_deadline_ = now + timing_.stop_timeout;
  stop_cycles_ = 0;
  if (clearing_cycles_ > 0) {  // a clear_fault in progress is answered now, not never
    clearing_cycles_ = 0;
    out.answer = answer(clearing_sequence_, Verdict::refused);
  }
}

std::optional<Answer> Supervisor::finish_clearing(const CycleInputs& in) noexcept {
  std::optional<FaultReason> still = check_motors(*in.motors, in.bus, limits_, in.now);
  if (!still && !in.measured_ok) still = inconsistent(in.now);
  if (!still) still = check_hot(*in.motors, limits_.temperature_fault, in.now);
  if (state_ == DaemonState::fault && latch_.clear(still)) {
    state_ = DaemonState::ready;
    commanded_ = false;
    return answer(clearing_sequence_, Verdict::accepted);
  }
  return answer(clearing_sequence_, Verdict::refused, still);
}

void Supervisor::latch(const FaultReason& reason, MonotonicTime now, Decision* out) noexcept {
  if (!latch_.latch(reason)) return;
  damping_until_ = may_move(state_) && commanded_ ? now + timing_.damping : now;
  state_ = DaemonState::fault;
  if (out) out->fault_latched = true;
}

void Supervisor::check_faults(const CycleInputs& in, Decision& out) noexcept {
  if (state_ == DaemonState::starting || state_ == DaemonState::stopping ||
      state_ == DaemonState::fault) {
    return;
  }
  if (auto fault = check_motors(*in.motors, in.bus, limits_, in.now)) {
    latch(*fault, in.now, &out);
    return;
  }
  if (in.foreign) {
    last_foreign_ =
        FaultReason{FaultKind::foreign_commander, in.foreign->motor, in.foreign->can_id, in.now};
    if (may_move(state_)) {  // someone else commands the motors this daemon drives
      latch(*last_foreign_, in.now, &out);
      return;
    }
  }
  if (state_ == DaemonState::enabled || state_ == DaemonState::disabling) {
    if (auto fault = check_run_mode(*in.motors, in.now)) {
      latch(*fault, in.now, &out);
      return;
    }
    const FollowingLimits window{limits_.following_window, limits_.following_time};
    if (auto fault = following_.check(*in.motors, window, in.now)) {
      latch(*fault, in.now, &out);
      return;
    }
  } else {
    following_.reset();  // the enable's hold starts from the measured pose: nothing to follow yet
  }
  if (may_move(state_) && !in.measured_ok) {
    latch(inconsistent(in.now), in.now, &out);
    return;
  }
  if (state_ != DaemonState::enabling) return;
  bool all_run = true;
  for (const auto& m : *in.motors) all_run = all_run && m.mode == robstride::MotorMode::run;
  if (all_run && enable_sent_) {
    state_ = DaemonState::enabled;
    restarted_ = {};  // set up again and its zero trusted
  } else if (in.now - enable_started_ > timing_.enable_timeout) {
    // The first motor short of the goal; bits: 0 for run mode, else 1 + the setting that did
    // not read back.
    int laggard = -1;
    std::uint32_t missing = 0;
    for (int i = 0; i < 3 && laggard < 0; ++i) {
      const MotorObservation& m = (*in.motors)[i];
      for (int k = 0; k < kSetupWrites && laggard < 0; ++k) {
        if (!enable_sent_ && !(m.setup_confirmed & (1u << k))) {
          laggard = i;
          missing = static_cast<std::uint32_t>(k + 1);
        }
      }
    }
    for (int i = 0; i < 3 && laggard < 0; ++i) {
      if ((*in.motors)[i].mode != robstride::MotorMode::run) laggard = i;
    }
    latch(FaultReason{FaultKind::enable_failed, laggard, missing, in.now}, in.now, &out);
  }
}

void Supervisor::check_temperatures(const CycleInputs& in, Decision& out) noexcept {
  // Counted in every state (an enable finds the count where it is); it latches only while the
  // wrist may move: at rest, the enable refused while a motor is hot is what keeps it so.
  const TemperatureLimits limits{limits_.temperature_warning, limits_.temperature_fault};
  temperature_.observe(*in.motors, limits);
  if (!may_move(state_)) return;
  if (auto fault = temperature_.overheated(*in.motors, limits, in.now)) latch(*fault, in.now, &out);
}

void Supervisor::check_restarts(const CycleInputs& in, Decision& out) noexcept {
  if (state_ == DaemonState::starting || state_ == DaemonState::stopping) return;
  while (auto restart = check_restarted(*in.motors, restarted_, in.now)) {
    restarted_[restart->motor] = true;
    if (!latch_.latched()) {
      latch(*restart, in.now, &out);
    } else {
      latch_.restarted(*restart);
    }
  }
}

void Supervisor::note_known_positions(const CycleInputs& in) noexcept {
  const MotorObservations& motors = *in.motors;
  const bool probing = state_ == DaemonState::ready || state_ == DaemonState::fault;
  if (!positions_known_ && state_ == DaemonState::ready) {
    // Start-up has just set up every drive and measured it.
    for (int i = 0; i < 3; ++i) known_position_[i] = probed_position_[i] = motors[i].position;
    positions_known_ = true;
  }
  const bool running = (state_ == DaemonState::enabled || state_ == DaemonState::disabling) &&
                       !check_run_mode(motors, in.now);
  for (int i = 0; i < 3; ++i) {
    // In run mode under this daemon it has not restarted since its enable; a probe's read-back
    // that shows the watchdog says the same of the moment the probe went out.
    if (running) {
      known_position_[i] = motors[i].position;
      positions_known_ = true;
    }
    if (motors[i].watchdog_confirmations != confirmations_seen_[i]) {
      confirmations_seen_[i] = motors[i].watchdog_confirmations;
      if (probing && !restarted_[i]) known_position_[i] = probed_position_[i];
    }
  }
}

std::optional<FaultReason> Supervisor::zero_doubt(const CycleInputs& in) const noexcept {
  for (int i = 0; i < 3; ++i) {
    if (!restarted_[i]) continue;
    if (!timing_.zero_stored[i]) {
      return FaultReason{FaultKind::motor_restarted, i, restart_bits(RestartSign::zero_not_stored),
                         in.now};
    }
    const double moved = std::abs((*in.motors)[i].position - known_position_[i]);
    if (!positions_known_ || !(moved <= kZeroTrustWindow)) {
      const auto mrad = static_cast<std::uint32_t>(std::min(moved, 1e6) * 1000.0);
      return FaultReason{FaultKind::motor_restarted, i, restart_bits(RestartSign::zero_moved, mrad),
                         in.now};
    }
  }
  return std::nullopt;
}

bool Supervisor::setup_confirmed(const CycleInputs& in) const noexcept {
  if (setup_step_ < kSetupWrites) return false;
  constexpr std::uint8_t all = (1u << kSetupWrites) - 1;
  for (const auto& m : *in.motors) {
    if ((m.setup_confirmed & all) != all) return false;
  }
  return true;
}

Drive Supervisor::stop_or_probe(const CycleInputs& in) noexcept {
  if (--probe_countdown_ > 0) return Drive::stop;
  probe_countdown_ = kProbeEvery;
  for (int i = 0; i < 3; ++i) probed_position_[i] = (*in.motors)[i].position;
  return Drive::probe;
}

Drive Supervisor::choose_drive(const CycleInputs& in) noexcept {
  switch (state_) {
    case DaemonState::starting:
      return Drive::stop;
    case DaemonState::ready:
      return stop_or_probe(in);
    case DaemonState::enabling:
      if (!enable_sent_ && !setup_confirmed(in)) return Drive::configure;
      return enable_sent_ ? Drive::hold : Drive::enable;
    case DaemonState::enabled:
      return Drive::follow;
    case DaemonState::disabling:
      if (ramping_ && in.now <= stop_deadline_) return Drive::ramp;
      if (ramping_) {  // the ramp did not come to rest in time: damp from here
        ramping_ = false;
        disable_damped_at_ = in.now + timing_.disable_damping;
      }
      if (in.now < disable_damped_at_) return Drive::damp;
      state_ = DaemonState::ready;
      commanded_ = false;
      return Drive::stop;
    case DaemonState::fault:
      if (in.now < damping_until_) return Drive::damp;
      if (clearing_cycles_ == timing_.clear_cycles) return Drive::stop_clearing;
      return stop_or_probe(in);
    case DaemonState::stopping:
      if (ramping_ && in.now <= stop_deadline_) return Drive::ramp;
      ramping_ = false;
      // Confirmation needs a reply to a stop frame: two cycles of stop frames at least.
      if (!any_in(*in.motors, robstride::MotorMode::run) && stop_cycles_ >= 2) {
        finished_ = true;
        stopped_cleanly_ = true;
      } else if (in.now > stop_deadline_ && stop_cycles_ >= 2) {
        finished_ = true;  // given up; stop frames went out twice at least
      }
      ++stop_cycles_;
      return Drive::stop;
  }
  return Drive::stop;
}

bool Supervisor::report(const SendReport& r) noexcept {
  if (r.drive == Drive::configure && r.frames == 3) ++setup_step_;
  if (r.drive == Drive::enable && r.frames == 3) enable_sent_ = true;
  // One motor that got a command may be moving: damping and the ramp apply from then on.
  if ((r.drive == Drive::hold || r.drive == Drive::follow || r.drive == Drive::ramp) &&
      r.frames > 0) {
    commanded_ = true;
  }
  if (r.at_rest && ramping_) {
    ramping_ = false;
    if (state_ == DaemonState::disabling) disable_damped_at_ = r.now + timing_.disable_damping;
  }
  if (!r.guard_failed) return false;
  if (state_ == DaemonState::stopping) {
    ramping_ = false;
    return false;
  }
  const bool was_latched = latch_.latched();
  latch(FaultReason{FaultKind::command_guard, *r.guard_failed, 0, r.now}, r.now, nullptr);
  return !was_latched && latch_.latched();
}

}  // namespace bytewrist::control
