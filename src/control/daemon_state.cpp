#include "bytewrist/control/daemon_state.hpp"

namespace bytewrist::control {

std::string_view to_string(DaemonState state) {
  switch (state) {
    case DaemonState::starting:
      return "starting";
    case DaemonState::ready:
      return "ready";
    case DaemonState::enabling:
      return "enabling";
    case DaemonState::enabled:
      return "enabled";
    case DaemonState::fault:
      return "fault";
    case DaemonState::stopping:
      return "stopping";
    case DaemonState::disabling:
      return "disabling";
  }
  return "unknown";
}

std::string_view to_string(Request request) {
  switch (request) {
    case Request::enable:
      return "enable";
    case Request::disable:
      return "disable";
    case Request::clear_fault:
      return "clear_fault";
    case Request::set:
      return "set";
    case Request::trajectory:
      return "trajectory";
    case Request::shutdown:
      return "shutdown";
    case Request::stop:
      return "stop";
  }
  return "unknown";
}

Verdict judge(DaemonState state, Request request) noexcept {
  using S = DaemonState;
  if (state == S::stopping)
    return request == Request::shutdown ? Verdict::already : Verdict::refused;
  if (state == S::starting)
    return request == Request::shutdown ? Verdict::accepted : Verdict::refused;
  switch (request) {
    case Request::enable:
      if (state == S::ready) return Verdict::accepted;
      // A disabling wrist is coming to rest: enabling it again would race the stop.
      return state == S::fault || state == S::disabling ? Verdict::refused : Verdict::already;
    case Request::disable:
      if (state == S::enabling || state == S::enabled) return Verdict::accepted;
      return Verdict::already;  // disabling already, or ready or fault: the motors are stopped
    case Request::stop:
      return may_move(state) ? Verdict::accepted : Verdict::already;
    case Request::clear_fault:
      return state == S::fault ? Verdict::accepted : Verdict::already;
    case Request::set:
      // Stored in ready too (applied after the next enable only if newer than it); never in fault.
      return state == S::fault ? Verdict::refused : Verdict::accepted;
    case Request::trajectory:
      // Followed from the commanded pose: never stored for a later enable.
      return state == S::enabled ? Verdict::accepted : Verdict::refused;
    case Request::shutdown:
      return Verdict::accepted;
  }
  return Verdict::refused;  // not a Request value
}

std::string_view refusal_reason(DaemonState state, Request request) noexcept {
  if (request == Request::trajectory) return "the wrist follows a trajectory only while enabled";
  if (state == DaemonState::stopping) return "the daemon is shutting down";
  if (state == DaemonState::starting) return "start-up has not finished";
  if (state == DaemonState::fault && (request == Request::enable || request == Request::set)) {
    return "a fault is latched; clear_fault first";
  }
  if (state == DaemonState::disabling && request == Request::enable) {
    return "the wrist is coming to rest after a disable; enable once it is ready (stop stops it "
           "at once)";
  }
  return "not accepted in this state";
}

bool may_move(DaemonState state) noexcept {
  return state == DaemonState::enabling || state == DaemonState::enabled ||
         state == DaemonState::disabling;
}

bool service_started(DaemonState state) noexcept {
  return state != DaemonState::starting;
}

bool service_stopping(DaemonState state) noexcept {
  return state == DaemonState::stopping;
}

}  // namespace bytewrist::control
