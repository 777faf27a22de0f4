// What the page may ask of the daemon, and who may ask: a view started without --control refuses
// every control request; with it a request must carry the token the program printed at start.
// Pure: the decision and the daemon request, no I/O.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/kinematics/workspace.hpp"

namespace bytewrist::view {

// An HTTP answer: status code and a JSON body {"ok": false, "error": sentence}.
struct Refusal {
  int http_status = 403;
  std::string sentence;
};

// A fresh random token (32 hex digits from the kernel's random source).
std::string new_token();

// Why the request may not command the daemon, or nullopt when it may.
std::optional<Refusal> refusal(bool control, const std::string& token, const std::string& given);

// The daemon request for a page's control body: {"cmd": "enable"|"disable"|"stop"|"clear_fault"},
// {"cmd": "set", "rpy": [roll, pitch, yaw]} with a pose inside the workspace, or {"cmd": "gains",
// "motor": 1..3, "kp": X, "kd": Y} (either gain may be left out; the daemon judges their bounds).
Expected<nlohmann::json, Refusal> daemon_request(const nlohmann::json& body,
                                                 const kinematics::Workspace& workspace);

}  // namespace bytewrist::view
