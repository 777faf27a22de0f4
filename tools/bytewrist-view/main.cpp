// bytewrist-view: the live view of one wrist in the browser (docs/view.md). One subscription to
// the daemon at a bounded rate, one embedded page, control only with --control and the token.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/rt/stop_signals.hpp"
#include "bytewrist/version.hpp"
#include "default_paths.hpp"
#include "view_server.hpp"

namespace {

using namespace bytewrist;
using json = nlohmann::json;

constexpr int kExitUsage = 2;
constexpr int kExitConfig = 78;

struct Options {
  ctl::CommonOptions common;
  std::string listen = "127.0.0.1:8787";
  bool control = false;
  std::string replay;
  double hz = 50.0;
  double history = 10.0;
  double temperature_warning = 80.0;
  double temperature_fault = 100.0;
};

struct Address {
  std::string host;
  int port = 0;
};

std::optional<Address> parse_listen(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    return std::nullopt;
  }
  const int number = std::stoi(port);
  if (number < 1 || number > 65535) return std::nullopt;
  return Address{text.substr(0, colon), number};
}

json page_info(const Options& options, const config::Config& config, const view::WristDrawing& d,
               const std::string& socket) {
  json motors = json::array();
  const auto bounds = config::gain_bounds(config);
  for (std::size_t i = 0; i < 3; ++i) {
    const config::MotorConfig& m = config.motors[i];
    const control::GainBounds& b = bounds[i];
    motors.push_back({{"id", m.id},
                      {"model", m.model},
                      {"kp", m.kp},
                      {"kd", m.kd},
                      {"kp_range", {b.kp_min, b.kp_max}},
                      {"kd_range", {b.kd_min, b.kd_max}}});
  }
  return {{"mode", options.replay.empty() ? "live" : "replay"},
          {"control", options.control},
          {"socket", socket},
          {"replay", options.replay},
          {"version", version::kVersion},
          {"history_s", options.history},
          {"hz", options.hz},
          {"geometry", d.geometry()},
          {"bitrate", config.can.bitrate},
          {"workspace",
           {{"radius", config.workspace.radius},
            {"margin", config.workspace.margin},
            {"yaw_limit", config.workspace.yaw_limit}}},
          {"temperature",
           {{"warning", options.temperature_warning}, {"fault", options.temperature_fault}}},
          {"motors", std::move(motors)}};
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{
      "bytewrist-view: the live view of a wrist in the browser (read-only unless "
      "--control)"};
  app.set_version_flag("--version", std::string("bytewrist-view ") + version::kText);
  app.add_option("--socket", options.common.socket,
                 "the daemon's socket (default: as bytewristctl)");
  app.add_option("--config", options.common.config_path,
                 "the wrist's config: geometry and actuation for the 3-D view, workspace, socket "
                 "(default: the installed example)");
  app.add_option("--listen", options.listen, "ADDR:PORT to serve the page on (loopback by default)")
      ->capture_default_str();
  app.add_flag("--control", options.control,
               "let the page enable, disable, stop, clear a fault and move the wrist, with the "
               "token printed at start");
  app.add_option("--replay", options.replay,
                 "show this flight-recorder dump or record CSV instead of a live daemon")
      ->check(CLI::ExistingFile);
  app.add_option("--rate", options.hz, "status subscription rate (Hz)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  app.add_option("--temperature-warning", options.temperature_warning,
                 "the page's temperature warning mark (°C) where the status gives none (the "
                 "daemon's limits.temperature_warning otherwise)")
      ->capture_default_str();
  app.add_option("--temperature-fault", options.temperature_fault,
                 "the page's temperature fault mark (°C) where the status gives none (the "
                 "daemon's limits.temperature_fault otherwise)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const auto address = parse_listen(options.listen);
  if (!address) {
    std::fprintf(stderr, "bytewrist-view: --listen %s: give ADDR:PORT, e.g. 127.0.0.1:8787\n",
                 options.listen.c_str());
    return kExitUsage;
  }
  if (!options.replay.empty() && options.control) {
    std::fprintf(stderr, "bytewrist-view: --replay shows a file: it has no wrist to control\n");
    return kExitUsage;
  }

  // The config: --config, else the installed example, else the shipped defaults (Table 1).
  config::Config config;
  const auto given_or_example = ctl::optional_config_path(options.common);
  const std::string config_path = given_or_example.value_or("the built-in defaults");
  if (given_or_example) {
    auto loaded = config::load_config_file(config_path);
    if (!loaded) {
      std::fprintf(stderr, "bytewrist-view: %s: %s\n", config_path.c_str(),
                   loaded.error().what().c_str());
      return kExitConfig;
    }
    config = *loaded;
  }
  std::string socket;
  try {
    socket = ctl::socket_path(options.common);
  } catch (const ctl::VerbError& error) {
    std::fprintf(stderr, "bytewrist-view: %s\n", error.what());
    return error.exit_code;
  }
  auto drawing = view::WristDrawing::create(config);
  if (!drawing) {
    std::fprintf(stderr, "bytewrist-view: %s: %s\n", config_path.c_str(), drawing.error().c_str());
    return kExitConfig;
  }
  auto workspace = kinematics::Workspace::create(config.workspace.radius, config.workspace.margin,
                                                 config.workspace.yaw_limit);
  if (!workspace) {
    std::fprintf(stderr, "bytewrist-view: %s: workspace: %s\n", config_path.c_str(),
                 workspace.error().message().c_str());
    return kExitConfig;
  }
  std::optional<view::Replay> replay;
  if (!options.replay.empty()) {
    auto loaded = view::Replay::load(options.replay);
    if (!loaded) {
      std::fprintf(stderr, "bytewrist-view: %s\n", loaded.error().c_str());
      return 1;
    }
    replay = std::move(*loaded);
  }

  // SIGTERM and SIGINT are taken by one thread, which stops the server; every other thread,
  // started after this, has them blocked.
  const sigset_t stop = rt::stop_signals();
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  view::ViewSetup setup;
  setup.socket = socket;
  setup.control = options.control;
  setup.token = options.control ? view::new_token() : std::string();
  setup.info = page_info(options, config, *drawing, socket);
  setup.drawing = &*drawing;
  setup.workspace = &*workspace;
  setup.replay = replay ? &*replay : nullptr;
  std::unique_ptr<view::LiveFeed> feed;
  if (!replay) {
    feed = std::make_unique<view::LiveFeed>(socket, options.hz, options.history + 2.0);
    setup.feed = feed.get();
  }

  httplib::Server server;
  view::add_routes(server, setup);
  if (!server.bind_to_port(address->host, address->port)) {
    std::fprintf(stderr,
                 "bytewrist-view: cannot listen on %s (in use, or not this machine's "
                 "address)\n",
                 options.listen.c_str());
    return 1;
  }
  const std::string url = "http://" + options.listen + "/";
  if (replay) {
    std::printf("bytewrist-view: serving %s: replay of %s (%zu rows)\n", url.c_str(),
                options.replay.c_str(), replay->rows());
  } else {
    std::printf("bytewrist-view: serving %s: live from %s at %g Hz, %s\n", url.c_str(),
                socket.c_str(), options.hz, options.control ? "with control" : "read-only");
  }
  if (options.control) {
    std::printf("bytewrist-view: control token %s (the page asks for it; or open %s#token=%s)\n",
                setup.token.c_str(), url.c_str(), setup.token.c_str());
  }
  std::fflush(stdout);

  std::thread stopper([&server, &stop] {
    int signal = 0;
    sigwait(&stop, &signal);
    server.stop();
  });
  const bool served = server.listen_after_bind();
  kill(getpid(), SIGTERM);  // lets the stopper end if the server ended by itself
  stopper.join();
  return served ? 0 : 1;
}
