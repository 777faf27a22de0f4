#include "control_gate.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

namespace bytewrist::view {
namespace {

using json = nlohmann::json;

Refusal bad_request(std::string sentence) {
  return {400, std::move(sentence)};
}

// Compares every character, so the time taken does not tell how much of a guess was right.
bool same(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ |= static_cast<unsigned char>(a[i] ^ b[i]);
  return differ == 0;
}

// The daemon judges the gains against the config's bounds; the view only passes well-formed ones.
Expected<json, Refusal> gains_request(const json& body) {
  const auto motor = body.find("motor");
  if (motor == body.end() || !motor->is_number_integer() || *motor < 1 || *motor > 3) {
    return unexpected(bad_request("gains needs \"motor\": 1, 2 or 3"));
  }
  json request{{"cmd", "gains"}, {"motor", *motor}};
  for (const char* name : {"kp", "kd"}) {
    const auto gain = body.find(name);
    if (gain == body.end()) continue;
    if (!gain->is_number() || !std::isfinite(gain->get<double>())) {
      return unexpected(
          bad_request(std::string("gains needs \"") + name + "\" as a finite number"));
    }
    request[name] = gain->get<double>();
  }
  if (request.size() == 2) return unexpected(bad_request("gains needs \"kp\", \"kd\" or both"));
  return request;
}

}  // namespace

std::string new_token() {
  std::random_device kernel;  // /dev/urandom on Linux
  std::string token;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(kernel()));
    token += part;
  }
  return token;
}

std::optional<Refusal> refusal(bool control, const std::string& token, const std::string& given) {
  if (!control) {
    return Refusal{403,
                   "this view was started without --control: it shows the wrist and commands "
                   "nothing (start bytewrist-view --control to command it from the page)"};
  }
  if (given.empty() || !same(given, token)) {
    return Refusal{403,
                   "wrong or missing control token: give the token bytewrist-view printed "
                   "when it started"};
  }
  return std::nullopt;
}

Expected<json, Refusal> daemon_request(const json& body, const kinematics::Workspace& workspace) {
  if (!body.is_object() || !body.contains("cmd") || !body["cmd"].is_string()) {
    return unexpected(bad_request("a control request is a JSON object with \"cmd\""));
  }
  const std::string cmd = body["cmd"];
  if (cmd == "enable" || cmd == "disable" || cmd == "stop" || cmd == "clear_fault") {
    return json{{"cmd", cmd}};
  }
  if (cmd == "gains") return gains_request(body);
  if (cmd != "set") {
    return unexpected(bad_request("unknown control command '" + cmd +
                                  "' (enable, disable, stop, clear_fault, set, gains)"));
  }
  const auto rpy = body.find("rpy");
  if (rpy == body.end() || !rpy->is_array() || rpy->size() != 3) {
    return unexpected(bad_request("set needs \"rpy\": [roll, pitch, yaw] in radians"));
  }
  std::array<double, 3> pose{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(*rpy)[i].is_number() || !std::isfinite((*rpy)[i].get<double>())) {
      return unexpected(bad_request("set needs three finite numbers in \"rpy\""));
    }
    pose[i] = (*rpy)[i].get<double>();
  }
  if (!workspace.contains({pose[0], pose[1], pose[2]})) {
    char sentence[200];
    std::snprintf(sentence, sizeof sentence,
                  "roll %.3f, pitch %.3f, yaw %.3f is outside the workspace (pitch² + roll² < "
                  "%.3f², |yaw| <= %.3f): nothing sent",
                  pose[0], pose[1], pose[2], workspace.radius(), workspace.yaw_limit());
    return unexpected(bad_request(sentence));
  }
  return json{{"cmd", "set"}, {"rpy", pose}};
}

}  // namespace bytewrist::view
