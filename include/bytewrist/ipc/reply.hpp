// Replies of the socket protocol and their wire form (pure): one JSON object and a newline per
// request, "ok" always present, "error" when false, the request's "id" echoed when it had one.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "bytewrist/ipc/request.hpp"

namespace bytewrist::ipc {

// What the daemon answers to set, trajectory, enable, disable and clear_fault.
struct Reply {
  bool ok = true;
  std::string error;                         // why, when !ok
  std::string_view code;                     // when !ok, a RequestErrorKind name ("" = none)
  std::optional<bool> clamped;               // set: the target was moved onto the workspace limit
  std::optional<std::array<double, 3>> rpy;  // set: the target the daemon will track (rad)
  std::string_view state;                    // the daemon state after the request ("" = omitted)
  // trajectory: its number of points and its times (CLOCK_MONOTONIC s)
  std::optional<std::size_t> points;
  std::optional<double> t0, t_end;
  // gains: the motor (1..3) and the gains the loop now commands it with
  std::optional<int> motor;
  std::optional<double> kp, kd;

  static Reply refused(std::string why, std::string_view code = {}) {
    Reply reply;
    reply.ok = false;
    reply.error = std::move(why);
    reply.code = code;
    return reply;
  }
};

// {"ok":true,"clamped":false,"rpy":[...],"state":"enabled","id":7}\n
std::string reply_line(const Reply& reply, const std::string& id);
// {"ok":false,"error":"...","code":"malformed_json"}\n
std::string error_line(const RequestError& error);
// The status object with "ok":true (status replies and subscription stream alike).
std::string status_line(const nlohmann::json& status, const std::string& id);
// {"ok":true,"subscribed":true,"hz":50}\n
std::string subscribed_line(double hz, const std::string& id);
// A refusal the server itself gives (too many clients, line too long): {"ok":false,"error":...}\n
std::string server_error_line(std::string_view code, std::string_view message);

}  // namespace bytewrist::ipc
