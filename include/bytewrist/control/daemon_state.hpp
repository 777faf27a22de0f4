// The daemon's states and which requests each accepts (pure). control::Supervisor owns the state
// and takes every transition through judge(); the socket side asks the same table before it
// forwards a setpoint or a trajectory, so one table answers the client and drives the loop.
//
//   starting ──► ready ──enable──► enabling ──all motors in run──► enabled
//                ▲ ▲ ◄──stop, or disable before any motion────┴───────────┤ disable while moving
//                │ └── at rest, then damping for timeouts.disable_damping ── disabling ◄─┘
//                │                         (stop: at once)
//                └──clear_fault (cause gone)── fault ◄── any fault (from any state but starting)
//   any state ──SIGTERM/SIGINT──► stopping (ramp to hold, stop all motors, exit)
#pragma once

#include <cstdint>
#include <string_view>

namespace bytewrist::control {

// disabling: a disable while moving brings the motion to rest within the acceleration limit and
// holds with damping before the drives stop.
enum class DaemonState : std::uint8_t {
  starting,
  ready,
  enabling,
  enabled,
  fault,
  stopping,
  disabling,
};
std::string_view to_string(DaemonState state);

// shutdown comes from SIGTERM/SIGINT, the others from clients. disable comes to rest first; stop
// stops the drives at once.
enum class Request : std::uint8_t { enable, disable, clear_fault, set, trajectory, shutdown, stop };
std::string_view to_string(Request request);

enum class Verdict : std::uint8_t {
  accepted,
  already,  // nothing to do: e.g. enable while enabled (answered ok)
  refused,  // not in this state (answered with an error saying why)
};

Verdict judge(DaemonState state, Request request) noexcept;

// Why `request` is refused in `state`, for the reply: "enable refused: a fault is latched (...)".
std::string_view refusal_reason(DaemonState state, Request request) noexcept;

// The states in which the drives may be commanded to move (enabling, enabled, disabling).
bool may_move(DaemonState state) noexcept;

// What a state tells the service manager: the service is up once start-up has finished (READY),
// and it is going down while stopping (STOPPING).
bool service_started(DaemonState state) noexcept;
bool service_stopping(DaemonState state) noexcept;

}  // namespace bytewrist::control
