#include <cmath>
#include <nlohmann/json.hpp>

#include "bytewrist/ipc/reply.hpp"

namespace bytewrist::ipc {
namespace {

using json = nlohmann::json;

// The id is kept as the client's JSON text; parse it back so it is echoed with its own type.
void add_id(json& object, const std::string& id) {
  if (!id.empty()) object["id"] = json::parse(id, nullptr, false);
}

// Strings from the daemon (a fault reason) may hold any bytes: never let them break the line.
std::string line_of(const json& object) {
  return object.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace

std::string reply_line(const Reply& reply, const std::string& id) {
  json object{{"ok", reply.ok}};
  if (!reply.ok) object["error"] = reply.error;
  if (!reply.ok && !reply.code.empty()) object["code"] = std::string(reply.code);
  if (reply.points) object["points"] = *reply.points;
  if (reply.t0) object["t0"] = *reply.t0;
  if (reply.t_end) object["t_end"] = *reply.t_end;
  if (reply.clamped) object["clamped"] = *reply.clamped;
  if (reply.motor) object["motor"] = *reply.motor;
  if (reply.kp) object["kp"] = *reply.kp;
  if (reply.kd) object["kd"] = *reply.kd;
  if (reply.rpy) {
    json rpy = json::array();
    for (double value : *reply.rpy) rpy.push_back(std::isfinite(value) ? json(value) : json());
    object["rpy"] = std::move(rpy);
  }
  if (!reply.state.empty()) object["state"] = std::string(reply.state);
  add_id(object, id);
  return line_of(object);
}

std::string error_line(const RequestError& error) {
  json object{
      {"ok", false}, {"error", error.message}, {"code", std::string(to_string(error.kind))}};
  add_id(object, error.id);
  return line_of(object);
}

std::string status_line(const json& status, const std::string& id) {
  json object = status;
  object["ok"] = true;
  add_id(object, id);
  return line_of(object);
}

std::string subscribed_line(double hz, const std::string& id) {
  json object{{"ok", true}, {"subscribed", true}, {"hz", hz}};
  add_id(object, id);
  return line_of(object);
}

std::string server_error_line(std::string_view code, std::string_view message) {
  return line_of(json{{"ok", false}, {"error", std::string(message)}, {"code", std::string(code)}});
}

}  // namespace bytewrist::ipc
