// The daemon's socket requests (docs/protocol.md, "Requests"), parsed strictly from one line of
// JSON. Pure: no I/O. Anything but a well-formed, known request with well-typed, finite, bounded
// fields is a RequestError saying what was wrong, so the daemon never acts on a half-understood
// request.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/timed_pose.hpp"

namespace bytewrist::ipc {

inline constexpr std::size_t kMaxRequestLine = 4096;  // bytes, without the newline
// A trajectory's line may be longer: kMaxTrajectoryPoints points at full precision fit.
inline constexpr std::size_t kMaxTrajectoryLine = 512 * 1024;
// A trajectory's line holds at most this many JSON values (objects, arrays, keys, numbers, ...): a
// point {"t":..,"rpy":[r,p,y]} is 8, the request's own fields a few more. They are counted before
// the tree is built, so that a line of many tiny values cannot grow the heap beyond what the
// largest real trajectory needs (the daemon keeps that much heap resident).
inline constexpr std::size_t kMaxTrajectoryValues = 8 * kMaxTrajectoryPoints + 16;
inline constexpr double kMinSubscribeHz = 1.0;
inline constexpr double kMaxSubscribeHz = 1000.0;
// Setpoint components beyond this are refused as nonsense rather than clamped (rad). Finite values
// within it reach the daemon, which clamps them onto the workspace and says so in its reply.
inline constexpr double kMaxSetpointMagnitude = 1000.0;
// A set's time-to-live (s), the dead-man of a setpoint stream: a few of the stream's periods. One
// longer than this is no dead-man (a client that froze would have the wrist go on that long): a
// mistake of the client, refused.
inline constexpr double kMaxSetpointTtl = 10.0;

enum class Command {
  status,
  set,
  enable,
  disable,
  clear_fault,
  subscribe,
  trajectory,
  stop,
  gains
};
std::string_view to_string(Command command);  // the wire name: "status", "clear_fault", ...

struct Request {
  Command command = Command::status;
  std::array<double, 3>
      rpy{};  // set: [roll, pitch, yaw] (rad), finite, |v| <= kMaxSetpointMagnitude
  // set: the time-to-live (s), in (0, kMaxSetpointTtl]: with no newer setpoint within it the
  // wrist comes to rest. None: the setpoint holds until the next.
  std::optional<double> ttl;
  double hz = 0.0;  // subscribe: kMinSubscribeHz..kMaxSubscribeHz
  // trajectory: 1..kMaxTrajectoryPoints points, t finite, the first >= 0, strictly increasing, rpy
  // as for set; t0 (CLOCK_MONOTONIC seconds) finite when given.
  std::vector<TimedPose> points;
  std::optional<double> t0;
  // gains: the motor (1..3, as status numbers them) and its new kp and/or kd, finite; their
  // bounds come from the config and are the daemon's to judge.
  int motor = 0;
  std::optional<double> kp, kd;
  std::string id;  // the client's optional "id" as JSON text ("" = none), echoed
};

enum class RequestErrorKind {
  too_long,         // the line exceeds kMaxRequestLine (kMaxTrajectoryLine for a trajectory)
  malformed_json,   // not parseable JSON
  number_overflow,  // a number that does not fit a double (1e400)
  not_an_object,    // valid JSON, but not an object
  bad_command,      // "cmd" missing or not a string
  unknown_command,  // "cmd" names no request
  unknown_field,    // a field the command does not take
  bad_field,        // a field of the wrong type, length or range
};
std::string_view to_string(RequestErrorKind kind);  // "too_long", "malformed_json", ...

struct RequestError {
  RequestErrorKind kind;
  std::string message;  // e.g. "set: rpy[1] must be finite and within +-1000 rad"
  std::string id;       // the request's "id" when it could be read, for the reply
};

Expected<Request, RequestError> parse_request(std::string_view line);

// Whether the start of a line is a trajectory request: a top-level "cmd" of "trajectory" within
// `head` (which may be cut anywhere), read without building the JSON tree.
bool names_trajectory_command(std::string_view head);

}  // namespace bytewrist::ipc
