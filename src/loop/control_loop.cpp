#include "bytewrist/loop/control_loop.hpp"

#include "bytewrist/config/loop_settings.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::loop {

namespace {

double milliseconds_between(MonotonicTime from, MonotonicTime to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

std::array<double, 3> to_array(const Eigen::Vector3d& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

ControlLoop::ControlLoop(const config::Config& config, control::Controller& controller,
                         can::CanBus& bus, LoopChannels& channels, FlightRecorder* recorder)
    : ControlLoop(config::loop_settings(config), controller, bus, channels, recorder) {}

ControlLoop::ControlLoop(const config::LoopSettings& settings, control::Controller& controller,
                         can::CanBus& bus, LoopChannels& channels, FlightRecorder* recorder)
    : period_(settings.period),
      controller_(controller),
      channels_(channels),
      recorder_(recorder),
      link_(settings.link, bus),
      supervisor_(settings.faults, settings.timing),
      targets_(settings.period, settings.setpoint_stale, channels.setpoints, channels.trajectories),
      timer_(settings.period, settings.rate_hz) {}

void ControlLoop::begin(MonotonicTime now) {
  supervisor_.begin();
  const auto& measured = controller_.measured();
  measured_ok_ = measured.has_value();
  // Start-up has just heard every motor: that is their first feedback (and their positions, so the
  // first cycles measure the real pose, never zeros).
  const std::array<double, 3> positions =
      measured_ok_ ? to_array(measured->motor) : std::array<double, 3>{};
  link_.start(measured_ok_ ? &positions : nullptr, now);
  targets_.begin(measured_ok_ ? measured->fk.rpy : Eigen::Vector3d::Zero());
  timer_.begin(now);
  publish(now, CycleTime{}, supervisor_.standing(), false);
}

void ControlLoop::cycle(MonotonicTime now) {
  const CycleTime time = timer_.tick(now);
  link_.discount(time.unheard);
  link_.read(now);
  measure();
  take_gains();
  const control::Decision decision = supervisor_.cycle(inputs(now, time));
  const bool start_failed = act_on(decision);
  targets_.update(decision, now, controller_.workspace(),
                  {controller_.shaped_pose(), controller_.shaped_rate()},
                  controller_.stopping_pose());
  control::SendReport report;
  report.now = now;
  report.drive = decision.drive;
  const Outgoing out = command(decision, time, report);
  if (start_failed) report.guard_failed = -1;
  send(out, report);
  const bool guard_latched = supervisor_.report(report);
  publish(now, time, decision, decision.fault_latched || guard_latched);
}

void ControlLoop::measure() {
  const control::MotorObservations& motors = link_.motors();
  for (const auto& m : motors) {
    if (!m.seen) {
      measured_ok_ = false;
      return;
    }
  }
  measured_ok_ =
      controller_
          .measure(Eigen::Vector3d(motors[0].position, motors[1].position, motors[2].position))
          .has_value();
}

void ControlLoop::take_gains() {
  GainsTable table;
  if (!channels_.gains.read(table) || table.sequence == gains_applied_) return;
  for (int i = 0; i < 3; ++i) {
    const MotorGains& g = table.motors[static_cast<std::size_t>(i)];
    if (g.sequence > gains_applied_) controller_.set_gains(i, g.kp, g.kd);
  }
  gains_applied_ = table.sequence;
}

control::CycleInputs ControlLoop::inputs(MonotonicTime now, const CycleTime& time) {
  control::CycleInputs in;
  in.now = now;
  in.motors = &link_.motors();
  in.bus = link_.health();
  in.measured_ok = measured_ok_;
  in.shutdown = channels_.shutdown.load(std::memory_order_acquire);
  in.own_stall = time.own_stall;
  in.foreign = link_.foreign();
  control::Request request{};
  std::uint64_t sequence = 0;
  if (channels_.requests.take(request, sequence)) {
    in.request = control::PendingRequest{request, sequence};
  }
  return in;
}

bool ControlLoop::act_on(const control::Decision& decision) {
  if (decision.forget_fault_words) link_.forget_fault_words();
  if (decision.idle || decision.entered_enabling) last_command_.reset();
  bool start_failed = false;
  if (decision.entered_enabling) {
    // The supervisor accepted the enable on a valid measurement, so there is one to start from;
    // were there not, nothing may move (reported as a guard failure).
    start_failed = !controller_.start_from_measured();
    targets_.restart_at(controller_.shaped_pose());
  }
  if (decision.start_ramp) targets_.head_for(controller_.stopping_pose());
  if (decision.answer) {
    const control::Answer& a = *decision.answer;
    RequestResult result;
    result.sequence = a.sequence;
    result.verdict = a.verdict;
    result.state = a.state;
    result.has_cause = a.cause.has_value();
    if (a.cause) result.cause = *a.cause;
    channels_.requests.answer(result);
  }
  return start_failed;
}

Outgoing ControlLoop::command(const control::Decision& decision, const CycleTime& time,
                              control::SendReport& report) {
  using control::Drive;
  using Kind = Outgoing::Kind;
  Outgoing out;
  std::optional<Expected<control::CycleCommand, control::CycleError>> step;
  switch (decision.drive) {
    case Drive::stop:
      return out;
    case Drive::stop_clearing:
      out.kind = Kind::stop_clearing;
      return out;
    case Drive::configure:
      out.kind = Kind::configure;
      out.step = decision.setup_step;
      return out;
    case Drive::probe:
      out.kind = Kind::probe;
      return out;
    case Drive::enable:
      out.kind = Kind::enable;
      return out;
    case Drive::damp:
      out.kind = Kind::operation;
      out.commands = controller_.damping_command();
      return out;
    case Drive::hold:
      step = controller_.step(targets_.hold(), Eigen::Vector3d::Zero(), time.dt);
      break;
    case Drive::follow:
      step = controller_.step(targets_.target(), targets_.target_rate(), time.dt);
      break;
    case Drive::ramp:
      // At rest it still goes out: a disable damps from there, a shutdown stops next cycle.
      step = controller_.step(targets_.target(), time.dt);
      report.at_rest = step->has_value() && controller_.at_rest();
      break;
  }
  if (step && step->has_value()) {
    last_command_ = **step;
    out.kind = Kind::operation;
    out.commands = last_command_->motors;
    return out;
  }
  // Nothing unguarded is ever sent: this cycle sends stop frames instead.
  if (step) report.guard_failed = step->error().motor;
  report.drive = Drive::stop;
  return out;
}

void ControlLoop::send(const Outgoing& out, control::SendReport& report) {
  const std::size_t count = link_.send(out);
  report.frames = static_cast<int>(count);
  using control::Drive;
  if (report.drive == Drive::hold || report.drive == Drive::follow || report.drive == Drive::ramp) {
    // Those positions are on the bus now: the next step's mixes.
    controller_.sent({count > 0, count > 1, count > 2});
  }
}

void ControlLoop::publish(MonotonicTime now, const CycleTime& time,
                          const control::Decision& decision, bool fault_latched) {
  StatusRecord& s = status_;
  s = StatusRecord{};
  s.stamp = now;
  s.state = decision.state;
  s.fault_latched = supervisor_.latch().latched();
  if (supervisor_.latch().reason()) s.fault = *supervisor_.latch().reason();
  const auto& measured = controller_.measured();
  s.measured_valid = measured_ok_;
  if (measured) {
    s.rpy_meas = to_array(measured->fk.rpy);
    s.theta_meas = to_array(measured->theta);
  }
  const bool commanding = last_command_ && decision.shows_command;
  s.rpy_cmd = commanding ? to_array(last_command_->rpy) : s.rpy_meas;
  const auto& reference_now = targets_.reference_now();
  s.rpy_target = !decision.follows_requests ? s.rpy_cmd
                 : reference_now            ? to_array(*reference_now)
                                            : to_array(targets_.target());
  s.rpy_goal = to_array(targets_.target());
  const Setpoint& setpoint = targets_.setpoint();
  s.rpy_setpoint = setpoint.rpy;
  s.setpoint_seen = setpoint.sequence != 0;
  const control::TrajectoryQueue& queue = targets_.trajectories();
  s.setpoint_stale = targets_.setpoint_stale() && queue.followed() == nullptr;
  s.setpoint_expired = targets_.setpoint_expired() && queue.followed() == nullptr;
  const control::Trajectory* shown = queue.followed() ? queue.followed() : queue.first_waiting();
  if (shown) {
    s.trajectory.present = true;
    s.trajectory.started = shown == queue.followed();
    s.trajectory.t0 = shown->t0();
    s.trajectory.t_end = shown->t_end();
    s.trajectory.points = shown->points();
    s.trajectory.lagging = s.trajectory.started && controller_.lag() > control::kLaggingTolerance;
  }
  s.setpoint_age_ms = s.setpoint_seen ? milliseconds_between(setpoint.stamp, now) : -1.0;
  const control::MotorObservations& motors = link_.motors();
  for (std::size_t i = 0; i < 3; ++i) {
    const control::MotorObservation& m = motors[i];
    MotorRecord& out = s.motors[i];
    out.id = link_.id(i);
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
    const control::VelocityScaleEstimator& scale = link_.velocity_scale(i);
    out.velocity_scale_known = scale.known();
    out.velocity_scale = scale.ratio();
    out.velocity_scale_off = scale.persistently_off();
    if (last_command_) {
      out.cmd_position = last_command_->motors[i].position;
      out.cmd_velocity = last_command_->motors[i].velocity;
    }
    s.bus.reply_misses += m.total_misses;
    out.kp = controller_.gains(static_cast<int>(i)).kp;
    out.kd = controller_.gains(static_cast<int>(i)).kd;
    out.temperature_warning = supervisor_.temperature_warning(static_cast<int>(i));
  }
  s.temperature_limit_warning = supervisor_.limits().temperature_warning;
  s.temperature_limit_fault = supervisor_.limits().temperature_fault;
  s.loop = timer_.timing(time.since_last);
  s.bus.state = link_.bus_state();
  const can::BusCounters& counters = link_.bus_counters();
  s.bus.tx = counters.tx;
  s.bus.rx = counters.rx;
  s.bus.tx_dropped = counters.tx_dropped;
  s.bus.error_frames = counters.error_frames;
  s.bus.unexpected_frames = link_.unexpected_frames();
  s.bus.foreign_frames = link_.foreign_frames();
  s.gains_applied = gains_applied_;
  // The latching cycle is the dump's last row; its dump is asked for before any snapshot shows
  // the fault, so that whoever sees the fault also finds the dump.
  if (recorder_) {
    recorder_->record(s);
    if (fault_latched) recorder_->request_dump();
  }
  channels_.snapshot.store(s);
}

void ControlLoop::run() {
  rt::DeadlineSchedule schedule(period_, rt::now());
  while (!finished()) {
    rt::sleep_until(schedule.current_deadline());
    // The cycle's one clock read: its time, and the wake-up against its deadline.
    const MonotonicTime wake = rt::now();
    timer_.woke(wake, schedule);
    cycle(wake);
  }
}

}  // namespace bytewrist::loop
