// bytewristctl: the bus verbs, for the daemon stopped and the motors on a CAN interface directly.
//   scan --iface IF   a device-ID request to every ID 0..127, paced; lists the motors that answer
//   commission [--iface IF] [--config FILE] [--yes]   moves each motor a little and checks that its
//     reported velocity matches the rate of its reported position (docs/commissioning.md)
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bus_session.hpp"
#include "bytewrist/can/open_bus.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/control/velocity_scale.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/stop_signals.hpp"
#include "default_paths.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

namespace rs = robstride;
using std::chrono::milliseconds;

int run_scan(const BusOptions& options, const CommonOptions& common, int pace_ms) {
  refuse_if_daemon_holds(options.iface, options.force, common);
  const rs::HostId host = host_id(options, common);
  auto owned_bus = open_or_throw(options.iface, can::robstride_any_motor_filters(host));
  can::CanBus& bus = *owned_bus;
  const rs::ModelRanges ranges = *rs::find_model("RS05");  // type 0 carries no scaled values
  std::multimap<int, rs::DeviceUid> found;                 // several at one ID: a shared ID

  const auto collect_until = [&](MonotonicTime deadline) {
    for (;;) {
      auto received = bus.receive(deadline);
      if (!received) {
        if (received.error() == can::ReceiveError::interface_down) {
          throw VerbError(kExitError, "interface " + options.iface + " is down");
        }
        return;
      }
      auto message = rs::decode(received->frame, ranges);
      if (!message) continue;
      if (const auto* reply = std::get_if<rs::DeviceIdReply>(&*message)) {
        const auto same = found.equal_range(reply->motor);
        if (std::none_of(same.first, same.second,
                         [&](const auto& entry) { return entry.second == reply->uid; })) {
          found.emplace(reply->motor, reply->uid);
        }
      }
    }
  };
  // One request at a time, paced: a burst of 128 requests makes every motor answer at once.
  for (int id = 0; id <= rs::kMaxMotorId; ++id) {
    send_or_throw(bus, rs::encode_device_id_request(host, static_cast<rs::MotorId>(id)));
    collect_until(rt::now() + milliseconds(pace_ms));
  }
  collect_until(rt::now() + milliseconds(options.reply_ms));

  for (const auto& [id, uid] : found) {
    if (common.json) {
      std::cout << nlohmann::json{{"id", id}, {"uid", hex(uid)}}.dump() << "\n";
    } else {
      std::cout << "motor " << id << "  uid " << hex(uid) << "\n";
    }
  }
  if (found.empty()) {
    std::fprintf(stderr, "bytewristctl: no motor answered on %s (host 0x%02X)\n",
                 options.iface.c_str(), host);
    return kExitError;
  }
  return 0;
}

// ---- commission ---------------------------------------------------------------------------------

struct SweepOptions {
  std::string iface;       // empty: the config's can.interface
  double amplitude = 0.1;  // rad about the start position
  double speed = 0.5;      // rad/s at the peak
  // Operation commands per second. The motor's velocity ripples within each command period (every
  // new position target kicks it), and a reply samples it at the period's start: the fit's bias
  // grows with the period (about 9 % at 200 Hz on the emulator), so the sweep commands at 1 kHz.
  int rate_hz = 1000;
  int cycles = 2;
  bool yes = false;
  bool force = false;
};

void throw_if_interrupted() {
  if (rt::StopSignalCatcher::flag() != 0)
    throw VerbError(kExitError, "interrupted: motors stopped");
}

// Stops every listed motor when it goes out of scope, however the check ends.
class StopOnExit {
 public:
  StopOnExit(can::CanBus& bus, rs::HostId host, std::vector<rs::MotorId> motors)
      : bus_(bus), host_(host), motors_(std::move(motors)) {}
  ~StopOnExit() {
    for (rs::MotorId id : motors_) {
      for (int attempt = 0; attempt < 3; ++attempt) {
        if (bus_.send(rs::encode_stop(host_, id))) break;
      }
    }
  }
  StopOnExit(const StopOnExit&) = delete;
  StopOnExit& operator=(const StopOnExit&) = delete;

 private:
  can::CanBus& bus_;
  rs::HostId host_;
  std::vector<rs::MotorId> motors_;
};

struct MotorUnderTest {
  rs::BusMotor bus;
  std::string model;
  double kp = 0, kd = 0;
};

struct Answer {
  rs::Feedback status;
  MonotonicTime received_at;
};

// The next status reply of `motor` before `deadline`; empty if none came.
std::optional<Answer> next_status(can::CanBus& bus, rs::HostId host, const MotorUnderTest& motor,
                                  MonotonicTime deadline) {
  const rs::BusMotor expected[] = {motor.bus};
  for (;;) {
    throw_if_interrupted();
    auto received = bus.receive(deadline);
    if (!received) {
      if (received.error() == can::ReceiveError::interface_down) {
        throw VerbError(kExitError, "the CAN interface went down");
      }
      return std::nullopt;
    }
    auto message = rs::decode_reply(received->frame, host, expected);
    if (!message) continue;
    if (const auto* status = std::get_if<rs::Feedback>(&*message)) {
      if (status->motor == motor.bus.id) return Answer{*status, received->received_at};
    }
  }
}

// Sends `frame` and returns the motor's status reply to it.
rs::Feedback ask(can::CanBus& bus, rs::HostId host, const MotorUnderTest& motor,
                 const CanFrame& frame, const char* what, int reply_ms) {
  send_or_throw(bus, frame);
  auto answer = next_status(bus, host, motor, rt::now() + milliseconds(reply_ms));
  if (!answer) {
    throw VerbError(kExitError,
                    "motor " + std::to_string(motor.bus.id) + " did not answer the " + what);
  }
  if (answer->status.faults != 0) {
    throw VerbError(kExitError, "motor " + std::to_string(motor.bus.id) + " reports faults " +
                                    fault_names(answer->status.faults).dump() + " after the " +
                                    what + "; clear them first");
  }
  return answer->status;
}

struct SweepResult {
  std::vector<control::MotionSample> samples;
  double start = 0;      // rad, where the motor was before the sweep
  double end = 0;        // rad, where it was after it, stopped
  double worst_lag = 0;  // rad, the largest |target - position| seen
};

// Enables the motor in operation control, sweeps it start + A·sin(w·t) for `cycles` periods (peak
// speed A·w), holds the start for 0.2 s, stops it. Every status reply of the sweep is a sample.
SweepResult sweep(can::CanBus& bus, rs::HostId host, const MotorUnderTest& motor,
                  const SweepOptions& options) {
  const rs::MotorId id = motor.bus.id;
  const std::string who = "motor " + std::to_string(id);
  constexpr int kReplyMs = 100;
  ask(bus, host, motor, rs::encode_stop(host, id), "stop", kReplyMs);
  auto run_mode =
      rs::encode_write_param(host, id, rs::param::run_mode, rs::ParamValue{std::uint8_t{0}});
  ask(bus, host, motor, *run_mode, "run_mode write", kReplyMs);
  // The drive's own watchdog: if this tool dies mid-sweep, the motor drops to reset by itself.
  auto watchdog = rs::encode_write_param(host, id, rs::param::canTimeout,
                                         rs::ParamValue{rs::can_timeout_ticks(0.1)});
  ask(bus, host, motor, *watchdog, "canTimeout write", kReplyMs);
  SweepResult result;
  result.start = ask(bus, host, motor, rs::encode_stop(host, id), "stop", kReplyMs).position;
  const rs::Feedback enabled =
      ask(bus, host, motor, rs::encode_enable(host, id), "enable", kReplyMs);
  if (enabled.mode != rs::MotorMode::run) {
    throw VerbError(kExitError, who + " did not enter run mode on the enable");
  }

  const double w = options.speed / options.amplitude;
  const double sweep_s = options.cycles * 2 * M_PI / w;
  const double hold_s = 0.2;
  const auto step = std::chrono::nanoseconds(1'000'000'000 / options.rate_hz);
  // The motor follows within a few mrad; a lag of the whole amplitude means it does not follow
  // (blocked, wrong gains, or a position range that is not the model's).
  const double max_lag = std::max(0.05, options.amplitude);
  // The sweep runs on the time actually elapsed, and each command waits a whole step for its
  // reply: a stall of this tool delays the sweep, it never counts as the motor's silence.
  const MonotonicTime t0 = rt::now();
  int silent_in_a_row = 0;
  for (;;) {
    const MonotonicTime sent_at = rt::now();
    const double t = std::chrono::duration<double>(sent_at - t0).count();
    if (t > sweep_s + hold_s) break;
    const bool sweeping = t <= sweep_s;
    rs::OperationCommand command;
    command.position = result.start + (sweeping ? options.amplitude * std::sin(w * t) : 0.0);
    command.velocity = sweeping ? options.amplitude * w * std::cos(w * t) : 0.0;
    command.kp = motor.kp;
    command.kd = motor.kd;
    auto frame = rs::encode_operation_control(id, command, motor.bus.ranges);
    if (!frame) throw VerbError(kExitError, who + ": " + std::string(frame.error().message()));
    send_or_throw(bus, frame->frame);
    bool answered = false;
    while (auto answer = next_status(bus, host, motor, sent_at + step)) {
      const rs::Feedback& status = answer->status;
      answered = true;
      if (status.faults != 0) {
        throw VerbError(kExitError,
                        who + " faulted during the sweep: " + fault_names(status.faults).dump());
      }
      if (status.mode != rs::MotorMode::run) {
        throw VerbError(kExitError, who + " left run mode during the sweep");
      }
      const double lag = std::abs(command.position - status.position);
      result.worst_lag = std::max(result.worst_lag, lag);
      if (lag > max_lag) {
        throw VerbError(kExitError, who + " does not follow: " + std::to_string(lag) +
                                        " rad from its target (blocked, gains, or model?)");
      }
      // The drive samples when the command reaches it, a frame time after it was sent: the send
      // time stamps the reply, free of this tool's own delays in reading it. A second reply in
      // one step replaces the first (that was the late answer to the step before).
      if (sweeping) {
        const double seconds = std::chrono::duration<double>(sent_at - t0).count();
        if (!result.samples.empty() && result.samples.back().t == seconds) {
          result.samples.back() = {seconds, status.position, status.velocity};
        } else {
          result.samples.push_back({seconds, status.position, status.velocity});
        }
      }
    }
    silent_in_a_row = answered ? 0 : silent_in_a_row + 1;
    if (silent_in_a_row >= 20) {
      throw VerbError(kExitError, who + " stopped answering during the sweep");
    }
  }
  result.end = ask(bus, host, motor, rs::encode_stop(host, id), "stop", kReplyMs).position;
  return result;
}

// The models whose manual velocity range is within 5 % of `range`.
std::string models_with_velocity_range(double range) {
  std::string names;
  for (const rs::ModelRanges& model : rs::all_models()) {
    if (std::abs(model.velocity - range) > 0.05 * range) continue;
    names += (names.empty() ? "" : ", ") + std::string(model.name);
  }
  return names;
}

std::string verdict(double ratio, const MotorUnderTest& motor) {
  if (control::velocity_scale_agrees(ratio)) return "ranges agree with the manual";
  char text[320];
  const double range = ratio * motor.bus.ranges.velocity;
  const std::string models = models_with_velocity_range(range);
  std::snprintf(text, sizeof text,
                "velocity scale off by ×%.2f: the drive may use other ranges (e.g. the SDK's) or "
                "the config's `model` is wrong (the drive acts as if its velocity range were "
                "±%.3g rad/s%s%s)",
                ratio, range, models.empty() ? "" : ", as the manual's ", models.c_str());
  return text;
}

int run_commission(const SweepOptions& options, const CommonOptions& common) {
  const std::string path = config_path(common);
  auto config = config::load_config_file(path);
  if (!config) throw VerbError(kExitConfig, path + ": " + config.error().what());
  const std::string iface = options.iface.empty() ? config->can.interface : options.iface;
  refuse_if_daemon_holds(iface, options.force, common);
  const auto host = static_cast<rs::HostId>(config->can.host_id);
  std::vector<MotorUnderTest> motors;
  std::vector<int> ids;
  std::vector<rs::MotorId> bus_ids;
  for (const auto& m : config->motors) {
    auto model = rs::find_model(m.model);
    if (!model)
      throw VerbError(kExitConfig, path + ": motor " + std::to_string(m.id) + ": " +
                                       std::string(model.error().message()));
    motors.push_back({{static_cast<rs::MotorId>(m.id), *model}, m.model, m.kp, m.kd});
    ids.push_back(m.id);
    bus_ids.push_back(static_cast<rs::MotorId>(m.id));
  }
  if (!options.yes) {
    if (!::isatty(STDIN_FILENO)) {
      throw VerbError(kExitError,
                      "refusing to move motors without confirmation: no terminal; "
                      "pass --yes");
    }
    std::fprintf(stderr,
                 "Each motor will be enabled and swept ±%.2f rad at up to %.2f rad/s about where "
                 "it is, one at a time. Proceed? [y/N] ",
                 options.amplitude, options.speed);
    std::string answer;
    if (!std::getline(std::cin, answer) || (answer != "y" && answer != "Y" && answer != "yes")) {
      throw VerbError(kExitError, "not confirmed; nothing sent");
    }
  }
  auto owned_bus = open_or_throw(iface, can::robstride_host_filters(host, ids));
  can::CanBus& bus = *owned_bus;
  const rt::StopSignalCatcher
      interrupt;  // SIGINT, SIGTERM: throw_if_interrupted() stops the motors
  const StopOnExit stop_on_exit(bus, host, bus_ids);

  int exit_code = 0;
  for (const MotorUnderTest& motor : motors) {
    const SweepResult swept = sweep(bus, host, motor, options);
    const auto fit = control::velocity_scale_ratio(swept.samples);
    if (!fit) {
      throw VerbError(kExitError, "motor " + std::to_string(motor.bus.id) + ": " +
                                      std::string(fit.error().message()));
    }
    const bool agrees = control::velocity_scale_agrees(fit->ratio);
    if (!agrees) exit_code = kExitError;
    const std::string text = verdict(fit->ratio, motor);
    if (common.json) {
      std::cout << nlohmann::json{{"id", motor.bus.id},
                                  {"model", motor.model},
                                  {"velocity_scale", fit->ratio},
                                  {"agrees", agrees},
                                  {"verdict", text},
                                  {"samples", fit->samples},
                                  {"travel", fit->travel},
                                  {"residual", fit->residual},
                                  {"worst_lag", swept.worst_lag},
                                  {"returned", swept.end - swept.start},
                                  {"torque_scale", nullptr}}
                       .dump()
                << std::endl;
    } else {
      std::printf(
          "motor %d (%s): velocity scale %.3f (%zu replies, %.3f rad travel, fit residual %.2g "
          "rad, back within %.1g rad): %s\n",
          motor.bus.id, motor.model.c_str(), fit->ratio, fit->samples, fit->travel, fit->residual,
          std::abs(swept.end - swept.start), text.c_str());
      std::fflush(stdout);
    }
  }
  if (!common.json) {
    std::printf("torque scale: not checked from the bus (docs/commissioning.md, \"Torque\")\n");
  }
  return exit_code;
}

}  // namespace

int run_commission_check(const std::string& iface, const CommonOptions& common) {
  SweepOptions options;
  options.iface = iface;
  options.yes = true;    // the doctor's --move is the consent
  options.force = true;  // the doctor checked the interlock
  return run_commission(options, common);
}

void add_bus_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  auto scan_options = std::make_shared<BusOptions>();
  auto pace_ms = std::make_shared<int>(2);
  CLI::App* scan = app.add_subcommand("scan", "list the motors answering a device-ID request");
  add_bus_options(scan, common, *scan_options);
  scan->add_option("--pace", *pace_ms, "milliseconds between two requests")
      ->check(CLI::Range(1, 1000));
  scan->add_option("--wait", scan_options->reply_ms, "milliseconds to wait for late replies")
      ->check(CLI::Range(1, 60000));
  scan->callback([&common, run, scan_options, pace_ms] {
    run([&common, scan_options, pace_ms] { return run_scan(*scan_options, common, *pace_ms); });
  });

  auto sweep_options = std::make_shared<SweepOptions>();
  CLI::App* commission = app.add_subcommand(
      "commission", "move each motor a little and check its velocity scale against its position");
  commission->add_option("--iface", sweep_options->iface,
                         "CAN interface (default: the config's can.interface)");
  commission->add_option("--config", common.config_path, "configuration: motors, models, gains");
  commission->add_flag("--yes", sweep_options->yes, "do not ask for confirmation");
  commission->add_flag("--force", sweep_options->force,
                       "run even while a bytewristd holds the interface");
  commission->add_flag("--json", common.json, "one JSON object per motor");
  commission->add_option("--amplitude", sweep_options->amplitude, "rad about the start")
      ->check(CLI::Range(0.02, 0.3));
  commission->add_option("--speed", sweep_options->speed, "peak rad/s")
      ->check(CLI::Range(0.1, 2.0));
  commission->callback([&common, run, sweep_options] {
    run([&common, sweep_options] { return run_commission(*sweep_options, common); });
  });
}

}  // namespace bytewrist::ctl
