// The daemon's states and which requests each accepts (pure). control::Supervisor owns the state
// and takes every transition through judge(); the socket side asks the same table before it
// forwards a setpoint or a trajectory, so one table answers the client and drives the loop.
//
//   starting ──► ready ──enable──► enabling ──all motors in run──► enabled
//                  ▲  ◄──disable──────┴──────────────────disable────────┘
//                  └──clear_fault (cause gone)── fault ◄── any fault (from any state but starting)
//   any state ──SIGTERM/SIGINT──► stopping (ramp to hold, stop all motors, exit)
#pragma once

#include <cstdint>
#include <string_view>

namespace bytewrist::control {

enum class DaemonState : std::uint8_t { starting, ready, enabling, enabled, fault, stopping };
std::string_view to_string(DaemonState state);

// shutdown comes from SIGTERM/SIGINT, the others from clients.
enum class Request : std::uint8_t { enable, disable, clear_fault, set, trajectory, shutdown };
std::string_view to_string(Request request);

enum class Verdict : std::uint8_t {
  accepted,
  already,  // nothing to do: e.g. enable while enabled (answered ok)
  refused,  // not in this state (answered with an error saying why)
};

Verdict judge(DaemonState state, Request request) noexcept;

// Why `request` is refused in `state`, for the reply: "enable refused: a fault is latched (...)".
std::string_view refusal_reason(DaemonState state, Request request) noexcept;

}  // namespace bytewrist::control
