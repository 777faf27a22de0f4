// bytewristctl: the online verbs, talking to the daemon over its socket through bytewrist::Client.
// Exit 3 when the daemon cannot be reached, 4 when it refuses (its message on stderr).
#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "bytewrist/config/gains_writer.hpp"
#include "bytewrist/ipc/client.hpp"
#include "bytewrist/ipc/socket_paths.hpp"
#include "bytewrist/ipc/status_csv.hpp"
#include "bytewrist/ipc/trajectory_chunks.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/stop_signals.hpp"
#include "circle_path.hpp"
#include "default_paths.hpp"
#include "trajectory_csv.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

using json = nlohmann::json;

[[noreturn]] void throw_client_error(const ipc::ClientError& error) {
  switch (error.kind) {
    case ipc::ClientError::Kind::unreachable:
      throw VerbError(kExitUnreachable, error.message);
    case ipc::ClientError::Kind::refused:
      throw VerbError(kExitRefused, "refused: " + error.message);
    case ipc::ClientError::Kind::protocol:
      break;
  }
  throw VerbError(kExitError, "bad reply from the daemon: " + error.message);
}

template <class T>
T or_throw(Expected<T, ipc::ClientError> result) {
  if (!result) throw_client_error(result.error());
  return std::move(*result);
}

ipc::Client connect(const CommonOptions& common) {
  return or_throw(ipc::connect_first(socket_candidates(common)));
}

std::string triple(const json& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < 3; ++i) {
    char text[32] = "null";
    if (values.is_array() && i < values.size() && values[i].is_number()) {
      std::snprintf(text, sizeof text, "%.4f", values[i].get<double>());
    }
    out += (i ? ", " : "") + std::string(text);
  }
  return out + "]";
}

std::string text_of(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

void print_status(const json& status, bool as_json) {
  if (as_json) {
    std::printf("%s\n", status.dump().c_str());
    return;
  }
  std::printf("state %s  fault %s\n", text_of(status.value("state", json())).c_str(),
              text_of(status.value("fault", json())).c_str());
  std::printf("rpy_cmd  %s\nrpy_meas %s\ntheta    %s\n",
              triple(status.value("rpy_cmd", json())).c_str(),
              triple(status.value("rpy_meas", json())).c_str(),
              triple(status.value("theta_meas", json())).c_str());
  for (const json& motor : status.value("motors", json::array())) {
    std::printf("motor %s  %-7s pos %s vel %s torque %s temp %s age_ms %s faults %s\n",
                text_of(motor.value("id", json())).c_str(),
                text_of(motor.value("mode", json())).c_str(),
                text_of(motor.value("position", json())).c_str(),
                text_of(motor.value("velocity", json())).c_str(),
                text_of(motor.value("torque", json())).c_str(),
                text_of(motor.value("temperature", json())).c_str(),
                text_of(motor.value("age_ms", json())).c_str(),
                motor.value("faults", json::array()).dump().c_str());
  }
  const json loop = status.value("loop", json::object());
  std::printf("loop %s Hz  cycles %s  overruns %s  period mean/p99/max %s/%s/%s us\n",
              text_of(loop.value("rate_hz", json())).c_str(),
              text_of(loop.value("cycles", json())).c_str(),
              text_of(loop.value("overruns", json())).c_str(),
              text_of(loop.value("period_mean_us", json())).c_str(),
              text_of(loop.value("period_p99_us", json())).c_str(),
              text_of(loop.value("period_max_us", json())).c_str());
}

void print_watch_line(const json& status, bool as_json) {
  if (as_json) {
    std::printf("%s\n", status.dump().c_str());
  } else {
    std::printf("%s cmd %s meas %s fault %s\n", text_of(status.value("state", json())).c_str(),
                triple(status.value("rpy_cmd", json())).c_str(),
                triple(status.value("rpy_meas", json())).c_str(),
                text_of(status.value("fault", json())).c_str());
  }
  std::fflush(stdout);
}

void print_reply(const json& reply, bool as_json, const char* what) {
  if (as_json) {
    std::printf("%s\n", reply.dump().c_str());
  } else if (reply.contains("state")) {
    std::printf("%s: ok (state %s)\n", what, text_of(reply["state"]).c_str());
  } else {
    std::printf("%s: ok\n", what);
  }
}

// An accepted enable is done once the drives confirmed their setup (a few cycles, longer over the
// USB-CAN module): the reply's state is then the enable's outcome, enabled or fault, and a script's
// next request finds the wrist enabled.
json until_enabling_ends(ipc::Client& client, json reply) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (reply.value("state", json()) == "enabling" && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const json status = or_throw(client.status());
    reply["state"] = status.value("state", json());
  }
  return reply;
}

// The subscription rate that samples every cycle of the loop (the protocol allows up to 1000 Hz).
double loop_rate_of(const json& status) {
  const json loop = status.value("loop", json::object());
  const double rate = loop.value("rate_hz", 0.0);
  return std::clamp(std::isfinite(rate) && rate > 0 ? rate : 500.0, 1.0, 1000.0);
}

// Writes status rows to a CSV from its own subscription, until stop() or `duration_s` (> 0).
class Recorder {
 public:
  Recorder(const std::string& path, ipc::Client subscription)
      : file_(path), subscription_(std::move(subscription)) {
    if (!file_) throw VerbError(kExitError, "cannot write " + path);
    file_ << ipc::status_csv_header() << "\n";
  }

  // Reads rows until stop() or until `duration_s` of daemon time has been recorded (0 = no limit).
  void run(double duration_s) {
    double t0 = NAN;
    std::uint64_t last_cycle = 0;
    while (!stopping_) {
      auto status = subscription_.next();
      if (!status) {
        error_ = status.error();
        return;
      }
      const json& row = *status;
      const double t = row.value("t", NAN);
      if (std::isnan(t0)) t0 = t;
      // The stream samples the newest state; a cycle seen twice is written once.
      const std::uint64_t cycle = row.value("loop", json::object()).value("cycles", 0ull);
      if (cycle != 0 && cycle == last_cycle) continue;
      last_cycle = cycle;
      file_ << ipc::status_csv_row(row, t0) << "\n";
      ++rows_;
      if (duration_s > 0 && std::isfinite(t) && t - t0 >= duration_s) return;
    }
  }
  void stop() { stopping_ = true; }
  std::size_t rows() const { return rows_; }
  const std::optional<ipc::ClientError>& error() const { return error_; }

 private:
  std::ofstream file_;
  ipc::Client subscription_;
  std::atomic<bool> stopping_{false};
  std::size_t rows_ = 0;
  std::optional<ipc::ClientError> error_;
};

std::array<double, 3> current_target(const json& status) {
  for (const char* key : {"rpy_cmd", "rpy_meas"}) {
    const json values = status.value(key, json());
    if (values.is_array() && values.size() == 3 && values[0].is_number() && values[1].is_number() &&
        values[2].is_number()) {
      return {values[0].get<double>(), values[1].get<double>(), values[2].get<double>()};
    }
  }
  throw VerbError(kExitError, "the daemon's status has no pose (rpy_cmd or rpy_meas)");
}

// A recording of the status beside a motion, on a connection of its own; finish() (or the
// destructor, when the motion fails) stops it.
class Recording {
 public:
  Recording(const std::string& csv_path, const std::string& socket, const json& status) {
    ipc::Client subscription = or_throw(ipc::Client::connect(socket));
    if (auto subscribed = subscription.subscribe(loop_rate_of(status)); !subscribed) {
      throw_client_error(subscribed.error());
    }
    recorder_ = std::make_unique<Recorder>(csv_path, std::move(subscription));
    thread_ = std::thread([this] { recorder_->run(0.0); });
  }
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;
  ~Recording() { stop(); }

  // Stops the recording; throws what ended it early, if anything did.
  void finish() {
    stop();
    if (recorder_->error()) throw_client_error(*recorder_->error());
  }
  std::size_t rows() const { return recorder_->rows(); }

 private:
  void stop() {
    if (!thread_.joinable()) return;
    recorder_->stop();
    thread_.join();
  }
  std::unique_ptr<Recorder> recorder_;
  std::thread thread_;
};

// How long a recording goes on past the motion, to see the pose settle on its last point.
constexpr auto kSettle = std::chrono::milliseconds(500);

// 128 + SIGINT, the shell's status for a program ended by Ctrl-C.
constexpr int kExitInterrupted = 130;

// A trajectory starts this far in the future, so that its first chunk arrives before its first
// point.
constexpr double kTrajectoryStartDelay_s = 0.2;

struct TrajectoryOutcome {
  std::size_t requests = 0;
  std::size_t clamped = 0;  // requests whose points the daemon moved onto the workspace limit
  bool lagging = false;     // the daemon said at some point that the wrist lagged behind
};

// The set that ends the running trajectory where the wrist is commanded now, then the exit.
[[noreturn]] void stop_trajectory(ipc::Client& control, const char* verb) {
  const json status = or_throw(control.status());
  const std::array<double, 3> here = current_target(status);
  (void)or_throw(control.set(here));
  throw VerbError(
      kExitInterrupted,
      std::string(verb) + ": interrupted; stopped the trajectory, holding " + triple(json(here)));
}

// Sends `points` (t relative to the start) as chunked trajectories starting shortly from now, then
// waits for their end and the settle, watching the daemon's status: a daemon that leaves
// "enabled" on the way has dropped the motion (exit 4).
TrajectoryOutcome run_trajectory(ipc::Client& control, const std::vector<TimedPose>& points,
                                 const char* verb) {
  // Ctrl-C or SIGTERM while a trajectory runs: the daemon would go on with the points already
  // sent, so the verb notices the signal, stops the motion and exits instead of dying on the spot.
  const rt::StopSignalCatcher interrupt;
  const double t0 = ipc::monotonic_seconds() + kTrajectoryStartDelay_s;
  const auto split = ipc::split_into_chunks(points, t0);
  if (!split)
    throw VerbError(kExitError, std::string(verb) + ": " + std::string(to_string(split.error())));
  const auto replies =
      or_throw(ipc::send_chunked(control, *split, [&] { return !interrupt.caught(); }));
  if (interrupt.caught()) stop_trajectory(control, verb);

  TrajectoryOutcome outcome;
  outcome.requests = replies.size();
  for (const json& reply : replies) outcome.clamped += reply.value("clamped", false) ? 1 : 0;
  const double settle_s = std::chrono::duration<double>(kSettle).count();
  const double done = split->t_end() + settle_s;
  for (;;) {
    const json status = or_throw(control.status());
    const std::string state = status.value("state", std::string());
    if (state != "enabled") {
      throw VerbError(kExitRefused, std::string(verb) + ": the daemon left the trajectory: state " +
                                        state + ", fault " +
                                        text_of(status.value("fault", json())));
    }
    const json trajectory = status.value("trajectory", json());
    if (trajectory.is_object() && trajectory.value("lagging", false)) outcome.lagging = true;
    const double now = ipc::monotonic_seconds();
    if (now >= done) break;
    const double wake = std::min(done, now + 0.1);
    rt::sleep_until(from_ns(static_cast<std::int64_t>(std::llround(wake * 1e9))));
    if (interrupt.caught()) stop_trajectory(control, verb);
  }
  return outcome;
}

struct CircleOptions {
  double radius = 0.68;  // rad: the paper's motion-range circle
  double period = 4.0;   // s per revolution
  int cycles = 1;
  double rate = 200.0;              // points per second
  double approach = 2.0;            // s to glide from the current pose onto the circle
  std::string mode = "trajectory";  // or "stream": one set per point
  std::string record_path;          // "" = no recording
};

int run_circle(const CommonOptions& common, const CircleOptions& c) {
  if (!(c.radius >= 0 && c.radius < 1.0) || !(c.period >= 0.2) || c.cycles < 1 ||
      !(c.rate >= 1 && c.rate <= 1000) || !(c.approach >= 0)) {
    throw VerbError(kExitError,
                    "circle: need 0 <= radius < 1 rad, period >= 0.2 s, cycles >= 1, rate 1..1000 "
                    "Hz, approach >= 0 s");
  }
  const bool streamed = c.mode == "stream";
  if (!streamed && c.mode != "trajectory") {
    throw VerbError(kExitError, "circle: --mode is trajectory or stream, not \"" + c.mode + "\"");
  }
  const std::string path = socket_path(common);
  ipc::Client control = or_throw(ipc::Client::connect(path));
  const json status = or_throw(control.status());
  const CirclePath circle{.radius = c.radius,
                          .period = c.period,
                          .cycles = c.cycles,
                          .approach = c.approach,
                          .start = current_target(status)};
  std::optional<Recording> recording;
  if (!c.record_path.empty()) recording.emplace(c.record_path, path, status);

  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / c.rate);
  json summary{{"mode", c.mode}, {"cycles", c.cycles}, {"period", c.period}, {"radius", c.radius}};
  std::string clamp_text;
  if (streamed) {
    std::size_t clamped = 0;
    const std::int64_t t0 = to_ns(rt::now());
    const std::vector<TimedPose> points = sample(circle, period_ns);
    // Every set but the last carries a ttl: should this program stall or die mid-stream, the
    // wrist comes to rest. The last, the deliberate end, is held.
    const double ttl = ipc::stream_ttl(c.rate);
    // Absolute deadlines on the monotonic clock: a late wake-up does not shift the later ones.
    for (std::size_t i = 0; i < points.size(); ++i) {
      rt::sleep_until(from_ns(t0 + std::llround(points[i].t * 1e9)));
      const bool last = i + 1 == points.size();
      const json reply =
          or_throw(control.set(points[i].rpy, last ? std::nullopt : std::optional(ttl)));
      if (reply.value("clamped", false)) ++clamped;
    }
    // Let the recording see the pose settle on the last point.
    if (recording) std::this_thread::sleep_for(kSettle);
    summary["setpoints_clamped"] = clamped;
    clamp_text = std::to_string(clamped) + " setpoint(s) clamped";
  } else {
    const auto points = sample(circle, period_ns);
    const TrajectoryOutcome outcome = run_trajectory(control, points, "circle");
    summary["points"] = points.size();
    summary["requests"] = outcome.requests;
    summary["requests_clamped"] = outcome.clamped;
    summary["lagging"] = outcome.lagging;
    clamp_text = std::to_string(points.size()) + " points in " + std::to_string(outcome.requests) +
                 " request(s), " + std::to_string(outcome.clamped) + " clamped" +
                 (outcome.lagging ? ", the wrist lagged" : "");
  }
  if (recording) {
    recording->finish();
    summary["record"] = c.record_path;
    summary["rows"] = recording->rows();
  }
  if (common.json) {
    std::printf("%s\n", summary.dump().c_str());
  } else {
    std::printf("circle (%s): %d cycle(s) of %.3g s at radius %.3g rad; %s", c.mode.c_str(),
                c.cycles, c.period, c.radius, clamp_text.c_str());
    if (recording) std::printf("; %zu rows in %s", recording->rows(), c.record_path.c_str());
    std::printf("\n");
  }
  return 0;
}

int run_play(const CommonOptions& common, const std::string& csv_path,
             const std::string& record_path) {
  std::ifstream file(csv_path);
  if (!file) throw VerbError(kExitError, "play: cannot read " + csv_path);
  const auto points = read_trajectory_csv(file);
  if (!points) throw VerbError(kExitError, "play: " + csv_path + ": " + points.error().message());

  const std::string path = socket_path(common);
  ipc::Client control = or_throw(ipc::Client::connect(path));
  std::optional<Recording> recording;
  if (!record_path.empty()) recording.emplace(record_path, path, or_throw(control.status()));
  const TrajectoryOutcome outcome = run_trajectory(control, *points, "play");
  json summary{{"file", csv_path},
               {"points", points->size()},
               {"duration", points->back().t},
               {"requests", outcome.requests},
               {"requests_clamped", outcome.clamped},
               {"lagging", outcome.lagging}};
  if (recording) {
    recording->finish();
    summary["record"] = record_path;
    summary["rows"] = recording->rows();
  }
  if (common.json) {
    std::printf("%s\n", summary.dump().c_str());
  } else {
    std::printf("play: %zu points over %.3f s from %s in %zu request(s), %zu clamped%s",
                points->size(), points->back().t, csv_path.c_str(), outcome.requests,
                outcome.clamped, outcome.lagging ? ", the wrist lagged" : "");
    if (recording) std::printf("; %zu rows in %s", recording->rows(), record_path.c_str());
    std::printf("\n");
  }
  return 0;
}

struct GainsOptions {
  int motor = 0;  // 1..3; 0: show (and --write) only
  std::optional<double> kp, kd;
  std::string write_path;
};

// Each motor's gains as the daemon's status shows them.
std::array<config::Gains, 3> gains_of(const json& status) {
  std::array<config::Gains, 3> gains{};
  const json motors = status.value("motors", json::array());
  for (std::size_t i = 0; i < 3; ++i) {
    const json motor = i < motors.size() ? motors[i] : json::object();
    if (!motor.value("kp", json()).is_number() || !motor.value("kd", json()).is_number()) {
      throw VerbError(kExitError, "gains: the daemon's status shows no gains for motor " +
                                      std::to_string(i + 1) + " (an older bytewristd?)");
    }
    gains[i] = {motor["kp"].get<double>(), motor["kd"].get<double>()};
  }
  return gains;
}

void write_gains_file(const std::string& path, const std::array<config::Gains, 3>& gains) {
  std::ifstream in(path);
  if (!in) throw VerbError(kExitError, "gains: cannot read " + path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto written = config::write_gains(text, gains);
  if (!written) throw VerbError(kExitConfig, "gains: " + path + ": " + written.error().what());
  // Beside it, then renamed over it: a reader never sees half a config.
  const std::string temporary = path + ".gains-tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << *written;
    if (!out.flush()) throw VerbError(kExitError, "gains: cannot write " + temporary);
  }
  struct stat mode {};
  if (::stat(path.c_str(), &mode) == 0) (void)::chmod(temporary.c_str(), mode.st_mode & 07777);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw VerbError(kExitError, "gains: cannot replace " + path);
  }
}

int run_gains(const CommonOptions& common, const GainsOptions& options) {
  if (options.motor == 0 && (options.kp || options.kd)) {
    throw VerbError(kExitError, "gains: --kp and --kd need --motor N (1, 2 or 3)");
  }
  if (options.motor != 0 && !options.kp && !options.kd) {
    throw VerbError(kExitError, "gains: --motor needs --kp, --kd or both");
  }
  ipc::Client client = connect(common);
  if (options.motor != 0) {
    json request{{"cmd", "gains"}, {"motor", options.motor}};
    if (options.kp) request["kp"] = *options.kp;
    if (options.kd) request["kd"] = *options.kd;
    const json reply = or_throw(client.request(request));
    if (common.json) std::printf("%s\n", reply.dump().c_str());
  }
  const json status = or_throw(client.status());
  const std::array<config::Gains, 3> gains = gains_of(status);
  if (!options.write_path.empty()) write_gains_file(options.write_path, gains);
  if (common.json) {
    if (options.motor == 0) {
      json motors = json::array();
      for (std::size_t i = 0; i < 3; ++i) {
        motors.push_back({{"motor", i + 1},
                          {"id", status["motors"][i].value("id", json())},
                          {"kp", gains[i].kp},
                          {"kd", gains[i].kd}});
      }
      std::printf("%s\n", json{{"motors", motors}}.dump().c_str());
    }
    if (!options.write_path.empty()) {
      std::printf("%s\n", json{{"written", options.write_path}}.dump().c_str());
    }
    return 0;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    std::printf("motor %zu (id %s): kp %g, kd %g\n", i + 1,
                text_of(status["motors"][i].value("id", json())).c_str(), gains[i].kp, gains[i].kd);
  }
  if (!options.write_path.empty()) {
    std::printf("gains: written into %s (kp and kd only)\n", options.write_path.c_str());
  }
  return 0;
}

void add_common(CLI::App* verb, CommonOptions& common) {
  verb->add_flag("--json", common.json, "one JSON object per line on stdout");
  verb->add_option("--config", common.config_path, "config whose ipc.socket to use");
  verb->add_option("--socket", common.socket,
                   "the daemon's socket (default: $BYTEWRIST_SOCKET, else the installed config's "
                   "ipc.socket, else /run/bytewrist/bytewrist.sock; where that is no socket, the "
                   "one wrist's socket in /run/bytewrist)");
  verb->add_option("--wrist", common.wrist,
                   "the wrist instance NAME (bytewrist@NAME): its socket /run/bytewrist/NAME.sock");
}

}  // namespace

void add_online_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  auto* status = app.add_subcommand("status", "show the daemon's state");
  add_common(status, common);
  status->callback([&common, run] {
    run([&common] {
      ipc::Client client = connect(common);
      print_status(or_throw(client.status()), common.json);
      return 0;
    });
  });

  auto* set = app.add_subcommand("set", "set the target orientation (rad)");
  add_common(set, common);
  auto rpy = std::make_shared<std::array<double, 3>>();
  set->add_option("ROLL", (*rpy)[0])->required();
  set->add_option("PITCH", (*rpy)[1])->required();
  set->add_option("YAW", (*rpy)[2])->required();
  auto set_ttl = std::make_shared<std::optional<double>>();
  set->add_option("--ttl", *set_ttl,
                  "seconds (0..10): with no newer set within it the wrist comes to rest");
  set->callback([&common, rpy, set_ttl, run] {
    run([&common, rpy, set_ttl] {
      for (double value : *rpy) {
        if (!std::isfinite(value)) throw VerbError(kExitError, "set: angles must be finite");
      }
      ipc::Client client = connect(common);
      const json reply = or_throw(client.set(*rpy, *set_ttl));
      if (common.json) {
        std::printf("%s\n", reply.dump().c_str());
      } else {
        std::printf("set: ok, target %s%s\n", triple(reply.value("rpy", json())).c_str(),
                    reply.value("clamped", false) ? " (clamped onto the workspace limit)" : "");
      }
      return 0;
    });
  });

  const struct {
    const char* name;
    const char* help;
    Expected<json, ipc::ClientError> (ipc::Client::*call)();
  } simple[] = {
      {"enable", "enable the motors (from the measured pose)", &ipc::Client::enable},
      {"disable", "bring the motion to rest, hold with damping, then stop the motors",
       &ipc::Client::disable},
      {"stop", "stop the motors at once (no ramp: the wrist goes limp)", &ipc::Client::stop},
      {"clear-fault", "clear a latched fault once its cause is gone", &ipc::Client::clear_fault},
  };
  for (const auto& verb : simple) {
    auto* sub = app.add_subcommand(verb.name, verb.help);
    add_common(sub, common);
    const auto call = verb.call;
    const std::string name = verb.name;
    sub->callback([&common, run, call, name] {
      run([&common, call, name] {
        ipc::Client client = connect(common);
        json reply = or_throw((client.*call)());
        if (name == "enable") reply = until_enabling_ends(client, std::move(reply));
        print_reply(reply, common.json, name.c_str());
        return 0;
      });
    });
  }

  auto* watch = app.add_subcommand("watch", "print the daemon's status as it changes");
  add_common(watch, common);
  auto watch_hz = std::make_shared<double>(10.0);
  auto watch_count = std::make_shared<int>(0);
  watch->add_option("--hz", *watch_hz, "status lines per second (1..1000)");
  watch->add_option("--count", *watch_count, "stop after this many lines (0 = until interrupted)");
  watch->callback([&common, watch_hz, watch_count, run] {
    run([&common, watch_hz, watch_count] {
      ipc::Client client = connect(common);
      if (auto subscribed = client.subscribe(*watch_hz); !subscribed) {
        throw_client_error(subscribed.error());
      }
      for (int n = 0; *watch_count == 0 || n < *watch_count; ++n) {
        print_watch_line(or_throw(client.next()), common.json);
      }
      return 0;
    });
  });

  auto* circle = app.add_subcommand(
      "circle",
      "the paper's motion-range test: a circle of tilt, after a glide onto it from the current "
      "pose; sent as time-stamped trajectories (--mode trajectory) or one set per point (stream)");
  add_common(circle, common);
  auto circle_options = std::make_shared<CircleOptions>();
  circle->add_option("--radius", circle_options->radius, "tilt radius (rad), default 0.68");
  circle->add_option("--period", circle_options->period, "seconds per revolution, default 4");
  circle->add_option("--cycles", circle_options->cycles, "revolutions, default 1");
  circle->add_option("--rate", circle_options->rate, "points per second, default 200");
  circle->add_option("--approach", circle_options->approach,
                     "seconds to glide onto the circle (arriving at its speed), default 2");
  circle->add_option("--mode", circle_options->mode,
                     "trajectory (default: the points as chunked trajectories, the daemon keeps "
                     "the time) or stream (a set per point at --rate)");
  circle->add_option("--record", circle_options->record_path, "write a CSV of the run");
  circle->callback([&common, circle_options, run] {
    run([&common, circle_options] { return run_circle(common, *circle_options); });
  });

  auto* play = app.add_subcommand(
      "play",
      "replay a CSV as time-stamped trajectories: columns t,roll,pitch,yaw, or a record CSV "
      "(its *_target columns, rows in state enabled); times from the first row, starting now");
  add_common(play, common);
  auto play_path = std::make_shared<std::string>();
  auto play_record = std::make_shared<std::string>();
  play->add_option("FILE", *play_path, "the CSV to replay")->required();
  play->add_option("--record", *play_record, "write a CSV of the run");
  play->callback([&common, play_path, play_record, run] {
    run([&common, play_path, play_record] { return run_play(common, *play_path, *play_record); });
  });

  auto* gains = app.add_subcommand(
      "gains",
      "show each motor's gains; with --motor, change them at run time (within the config's "
      "control.tuning_factor); with --write, write them into a config file");
  add_common(gains, common);
  auto gains_options = std::make_shared<GainsOptions>();
  gains->add_option("--motor", gains_options->motor, "the motor to change: 1, 2 or 3")
      ->check(CLI::Range(1, 3));
  gains->add_option("--kp", gains_options->kp, "its new position gain (N*m/rad)");
  gains->add_option("--kd", gains_options->kd, "its new velocity gain (N*m*s/rad)");
  gains->add_option("--write", gains_options->write_path,
                    "write the daemon's gains into this config file (only kp and kd change)");
  gains->callback([&common, gains_options, run] {
    run([&common, gains_options] { return run_gains(common, *gains_options); });
  });

  auto* record = app.add_subcommand("record", "record the status at loop rate into a CSV");
  add_common(record, common);
  auto duration = std::make_shared<double>(0.0);
  auto record_path = std::make_shared<std::string>();
  record->add_option("--duration", *duration, "seconds to record")->required();
  record->add_option("FILE", *record_path, "the CSV to write")->required();
  record->callback([&common, duration, record_path, run] {
    run([&common, duration, record_path] {
      if (!(*duration > 0)) throw VerbError(kExitError, "record: --duration must be positive");
      ipc::Client client = connect(common);
      const json status = or_throw(client.status());
      if (auto subscribed = client.subscribe(loop_rate_of(status)); !subscribed) {
        throw_client_error(subscribed.error());
      }
      Recorder recorder(*record_path, std::move(client));
      recorder.run(*duration);
      if (recorder.error()) throw_client_error(*recorder.error());
      if (common.json) {
        std::printf("%s\n",
                    json{{"record", *record_path}, {"rows", recorder.rows()}}.dump().c_str());
      } else {
        std::printf("record: %zu rows in %s\n", recorder.rows(), record_path->c_str());
      }
      return 0;
    });
  });
}

}  // namespace bytewrist::ctl
