#include "view_server.hpp"

#include <cstdlib>
#include <string_view>

#include "bytewrist/ipc/client.hpp"
#include "page_assets.hpp"

namespace bytewrist::view {
namespace {

using json = nlohmann::json;

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void refuse(httplib::Response& res, const Refusal& refusal) {
  send_json(res, refusal.http_status, {{"ok", false}, {"error", refusal.sentence}});
}

std::uint64_t number_param(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return 0;
  return std::strtoull(req.get_param_value(name).c_str(), nullptr, 10);
}

// The measured motor positions of a status object, when all three are numbers.
std::optional<std::array<double, 3>> motor_positions(const json& status) {
  if (!status.is_object() || !status.contains("motors") || !status["motors"].is_array() ||
      status["motors"].size() != 3) {
    return std::nullopt;
  }
  std::array<double, 3> motor{};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& m = status["motors"][i];
    if (!m.is_object() || !m.contains("position") || !m["position"].is_number()) {
      return std::nullopt;
    }
    motor[i] = m["position"].get<double>();
  }
  return motor;
}

json drawn(const Expected<json, std::string>& pose) {
  return pose ? *pose : json{{"error", pose.error()}};
}

void control(const ViewSetup& setup, const httplib::Request& req, httplib::Response& res) {
  if (auto refused = refusal(setup.control, setup.token, req.get_header_value(kTokenHeader))) {
    refuse(res, *refused);
    return;
  }
  const json body = json::parse(req.body, nullptr, false);
  auto request = daemon_request(body, *setup.workspace);
  if (!request) {
    refuse(res, request.error());
    return;
  }
  auto client = ipc::Client::connect(setup.socket);
  if (!client) {
    refuse(res, {503, client.error().message});  // names the socket and why
    return;
  }
  auto reply = client->request(*request);
  if (!reply) {
    const bool refused = reply.error().kind == ipc::ClientError::Kind::refused;
    refuse(res, {refused ? 409 : 503, "the daemon " +
                                          std::string(refused ? "refused: " : "did not answer: ") +
                                          reply.error().message});
    return;
  }
  send_json(res, 200, {{"ok", true}, {"request", *request}, {"reply", *reply}});
}

}  // namespace

void add_routes(httplib::Server& server, const ViewSetup& setup) {
  server.set_default_headers({{"Content-Security-Policy", kContentSecurityPolicy},
                              {"Cache-Control", "no-store"},
                              {"X-Content-Type-Options", "nosniff"}});
  for (const PageAsset& asset : page_assets()) {
    const auto serve = [&asset](const httplib::Request&, httplib::Response& res) {
      res.set_content(asset.body.data(), asset.body.size(),
                      std::string(content_type(asset.url)).c_str());
    };
    server.Get(std::string(asset.url), serve);
    if (asset.url == "/index.html") server.Get("/", serve);
  }
  server.Get("/api/info", [&setup](const httplib::Request&, httplib::Response& res) {
    send_json(res, 200, setup.info);
  });
  if (setup.feed != nullptr) {
    server.Get("/api/live", [&setup](const httplib::Request& req, httplib::Response& res) {
      json answer = setup.feed->since(number_param(req, "since"));
      const auto motor = motor_positions(answer["status"]);
      answer["pose"] = motor ? drawn(setup.drawing->from_motors(*motor))
                             : json{{"error", "no measured motor positions yet"}};
      send_json(res, 200, answer);
    });
  }
  if (setup.replay != nullptr) {
    server.Get("/api/replay", [&setup](const httplib::Request&, httplib::Response& res) {
      send_json(res, 200, setup.replay->summary());
    });
    server.Get("/api/replay/row", [&setup](const httplib::Request& req, httplib::Response& res) {
      const auto row = setup.replay->row(number_param(req, "i"));
      if (!row) {
        refuse(res, {404, row.error()});
        return;
      }
      json answer = *row;
      answer["pose"] = drawn(setup.replay->pose(number_param(req, "i"), *setup.drawing));
      send_json(res, 200, answer);
    });
  }
  server.Post("/api/control", [&setup](const httplib::Request& req, httplib::Response& res) {
    control(setup, req, res);
  });
}

std::string_view content_type(std::string_view url) {
  const auto ends = [url](std::string_view tail) { return url.ends_with(tail); };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  return "text/plain; charset=utf-8";
}

}  // namespace bytewrist::view
