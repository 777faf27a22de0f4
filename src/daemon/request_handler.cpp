#include "bytewrist/daemon/request_handler.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "bytewrist/control/shaping.hpp"
#include "bytewrist/daemon/status.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::daemon {

namespace {

ipc::Reply refused(control::Request request, control::DaemonState state,
                   const control::FaultReason* cause, const loop::StatusRecord& now) {
  std::string why =
      std::string(to_string(request)) + " refused in state " + std::string(to_string(state)) + ": ";
  const std::array<int, 3> ids = loop::motor_ids(now);
  if (cause) {
    why += (request == control::Request::clear_fault ? "the cause is still present: " : "") +
           cause->describe(ids);
  } else {
    why += control::refusal_reason(state, request);
    if (now.fault_latched) why += " (" + now.fault.describe(ids) + ")";
  }
  ipc::Reply reply = ipc::Reply::refused(why);
  reply.state = to_string(state);
  return reply;
}

}  // namespace

ipc::Reply LoopRequestHandler::handle(const ipc::Request& request) {
  const loop::StatusRecord now = channels_.snapshot.load();
  switch (request.command) {
    case ipc::Command::set:
      return set(request, now);
    case ipc::Command::trajectory:
      return trajectory(request, now);
    case ipc::Command::enable:
      return forward(control::Request::enable);
    case ipc::Command::disable:
      return forward(control::Request::disable);
    case ipc::Command::stop:
      return forward(control::Request::stop);
    case ipc::Command::clear_fault:
      return forward(control::Request::clear_fault);
    case ipc::Command::gains:
      return gains(request, now);
    default:
      return ipc::Reply::refused("not a request the daemon handles here");
  }
}

nlohmann::json LoopRequestHandler::snapshot() {
  nlohmann::json status = to_status(channels_.snapshot.load(), realtime_.load());
  const std::string dump = dumps_ ? dumps_->last_written() : std::string();
  status["fault_dump"] = dump.empty() ? nlohmann::json() : nlohmann::json(dump);
  return status;
}

ipc::Reply LoopRequestHandler::set(const ipc::Request& request, const loop::StatusRecord& now) {
  if (control::judge(now.state, control::Request::set) == control::Verdict::refused) {
    return refused(control::Request::set, now.state, nullptr, now);
  }
  const Eigen::Vector3d rpy(request.rpy[0], request.rpy[1], request.rpy[2]);
  const auto clamped = control::clamp_setpoint_from(workspace_, rpy, now.rpy_cmd[2]);
  if (!clamped) return ipc::Reply::refused(clamped.error().message());
  // The parser bounds the ttl to (0, 10] s: it fits, and a tiny one stays one (0 is "none").
  using std::chrono::nanoseconds;
  const nanoseconds ttl =
      request.ttl
          ? std::max(std::chrono::round<nanoseconds>(std::chrono::duration<double>(*request.ttl)),
                     nanoseconds{1})
          : nanoseconds{0};
  channels_.setpoints.write({clamped->rpy[0], clamped->rpy[1], clamped->rpy[2]}, rt::now(), ttl);
  ipc::Reply reply;
  reply.clamped = clamped->clamped;
  reply.rpy = std::array<double, 3>{clamped->rpy[0], clamped->rpy[1], clamped->rpy[2]};
  reply.state = to_string(now.state);
  return reply;
}

// Built here, off the loop, into a plan of the exchange; the loop takes it over at its start.
ipc::Reply LoopRequestHandler::trajectory(const ipc::Request& request,
                                          const loop::StatusRecord& now) {
  if (control::judge(now.state, control::Request::trajectory) != control::Verdict::accepted) {
    return refused(control::Request::trajectory, now.state, nullptr, now);
  }
  control::Trajectory* plan = free_plan();
  if (plan == nullptr) {
    return ipc::Reply::refused(
        "trajectory refused: the loop holds the most trajectories it can (one followed, the "
        "rest waiting for their start) and freed none in " +
        std::to_string(plan_wait_ms_) + " ms; send a later one when one has started");
  }
  const double t0 = request.t0 ? *request.t0 : to_seconds(rt::now());
  if (auto built = plan->build(request.points, t0, workspace_, channels_.setpoints.written());
      !built) {
    return ipc::Reply::refused("trajectory: " + built.error().message(), "bad_field");
  }
  ipc::Reply reply;
  reply.points = plan->points();
  reply.t0 = plan->t0();
  reply.t_end = plan->t_end();
  reply.clamped = plan->clamped();
  reply.state = to_string(now.state);
  channels_.trajectories.submit(plan);  // the loop's from here on
  return reply;
}

// Judged here against the configured bounds, applied by the loop at its next cycle; the reply
// waits for that cycle's snapshot, so that status shows the new gains once it is given.
ipc::Reply LoopRequestHandler::gains(const ipc::Request& request, const loop::StatusRecord& now) {
  if (now.state == control::DaemonState::starting || now.state == control::DaemonState::stopping) {
    ipc::Reply reply =
        ipc::Reply::refused("gains refused in state " + std::string(to_string(now.state)) + ": " +
                            std::string(control::refusal_reason(now.state, control::Request::set)));
    reply.state = to_string(now.state);
    return reply;
  }
  const int motor = request.motor - 1;  // the parser admits 1..3
  const loop::MotorRecord& current = now.motors[static_cast<std::size_t>(motor)];
  const double kp = request.kp.value_or(current.kp), kd = request.kd.value_or(current.kd);
  if (auto ok = control::check_gains(gain_bounds_[static_cast<std::size_t>(motor)], motor, kp, kd);
      !ok) {
    return ipc::Reply::refused("gains refused: " + ok.error().message());
  }
  const std::uint64_t change = channels_.gains.write(motor, kp, kd);
  const MonotonicTime until = rt::now() + std::chrono::milliseconds(answer_timeout_ms_);
  loop::StatusRecord applied = channels_.snapshot.load();
  while (applied.gains_applied < change && rt::now() < until) {
    rt::sleep_until(rt::now() + std::chrono::milliseconds(1));
    applied = channels_.snapshot.load();
  }
  if (applied.gains_applied < change) {
    return ipc::Reply::refused("the control loop did not answer in time");
  }
  ipc::Reply reply;
  reply.motor = request.motor;
  reply.kp = applied.motors[static_cast<std::size_t>(motor)].kp;
  reply.kd = applied.motors[static_cast<std::size_t>(motor)].kd;
  reply.state = to_string(applied.state);
  return reply;
}

control::Trajectory* LoopRequestHandler::free_plan() {
  const MonotonicTime until = rt::now() + std::chrono::milliseconds(plan_wait_ms_);
  control::Trajectory* plan = channels_.trajectories.acquire();
  while (plan == nullptr && rt::now() < until) {
    rt::sleep_until(rt::now() + std::chrono::milliseconds(1));
    plan = channels_.trajectories.acquire();
  }
  return plan;
}

ipc::Reply LoopRequestHandler::forward(control::Request request) {
  const auto result = channels_.requests.submit(request, answer_timeout_ms_);
  if (!result) return ipc::Reply::refused("the control loop did not answer in time");
  if (result->verdict == control::Verdict::refused) {
    return refused(request, result->state, result->has_cause ? &result->cause : nullptr,
                   channels_.snapshot.load());
  }
  ipc::Reply reply;
  reply.state = to_string(result->state);
  return reply;
}

}  // namespace bytewrist::daemon
