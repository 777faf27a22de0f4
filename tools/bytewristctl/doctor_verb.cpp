// bytewristctl doctor [--config FILE] [--iface IF] [--move] [--json]: one report of the bus and of
// every configured motor, each finding with a severity (ok, warn, fail) and one sentence saying
// what to do; exit 0 when none fails. The first thing to run when something is wrong.
#include <dirent.h>
#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bringup_reads.hpp"
#include "bus_session.hpp"
#include "bytewrist/can/open_bus.hpp"
#include "bytewrist/robstride/interface_address.hpp"
#include "bytewrist/rt/clock.hpp"
#include "default_paths.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

namespace rs = robstride;

struct Finding {
  std::string severity;  // "ok", "warn", "fail"
  std::string subject;   // "interface vcan0", "motor 2"
  std::string finding;
  std::string advice;  // what to do; empty when nothing needs doing
};

class Report {
 public:
  explicit Report(bool json) : json_(json) {}
  void add(const std::string& severity, const std::string& subject, const std::string& finding,
           const std::string& advice = "") {
    const Finding f{severity, subject, finding, advice};
    failed_ = failed_ || severity == "fail";
    if (json_) {
      std::cout << nlohmann::json{{"severity", f.severity},
                                  {"subject", f.subject},
                                  {"finding", f.finding},
                                  {"do", f.advice.empty() ? nlohmann::json(nullptr)
                                                          : nlohmann::json(f.advice)}}
                       .dump()
                << std::endl;
    } else {
      std::printf("%-5s %s: %s%s%s\n", f.severity.c_str(), f.subject.c_str(), f.finding.c_str(),
                  f.advice.empty() ? "" : ". Do: ", f.advice.c_str());
      std::fflush(stdout);
    }
  }
  bool failed() const { return failed_; }

 private:
  bool json_;
  bool failed_ = false;
};

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  if (!in || !std::getline(in, text)) return std::nullopt;
  return text;
}

// `ip -details -statistics -json link show IF`: the CAN netdev's bit timing, restart-ms, state
// and error counters, which only netlink knows.
nlohmann::json ip_details(const std::string& name) {
  const std::string command =
      "ip -details -statistics -json link show dev '" + name + "' 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) return nullptr;
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe.get())) > 0) text.append(buffer, n);
  const auto parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_array() || parsed.empty()) return nullptr;
  return parsed[0];
}

// Returns whether the bus can be opened at all.
bool check_socketcan(Report& report, const std::string& name, int bitrate) {
  const std::string subject = "interface " + name;
  const std::string sys = "/sys/class/net/" + name;
  if (!read_text(sys + "/type")) {
    report.add("fail", subject, "does not exist",
               "check the name (`ip link`), load the adapter's driver or plug the adapter in");
    return false;
  }
  const auto flags = read_text(sys + "/flags");
  const bool up = flags && (std::stoul(*flags, nullptr, 16) & 0x1) != 0;
  const nlohmann::json details = ip_details(name);
  const std::string kind =
      details.is_object() ? details.value("/linkinfo/info_kind"_json_pointer, std::string()) : "";
  const bool virtual_can = kind == "vcan";
  if (!up) {
    report.add("fail", subject, "is down",
               virtual_can ? "sudo ip link set " + name + " up"
                           : "sudo ip link set " + name + " up type can bitrate " +
                                 std::to_string(bitrate) + " restart-ms 100");
    return false;
  }
  report.add("ok", subject, std::string("up") + (virtual_can ? " (virtual CAN)" : ""));
  const auto queue = read_text(sys + "/tx_queue_len");
  const long length = queue ? std::stol(*queue) : -1;
  if (length > 0 && length < 100) {
    report.add("warn", subject,
               "txqueuelen " + std::to_string(length) +
                   ": a burst of frames beyond it is dropped while the interface reads UP",
               "sudo ip link set " + name + " txqueuelen 1000");
  } else if (length >= 100) {
    report.add("ok", subject, "txqueuelen " + std::to_string(length));
  }
  if (virtual_can || !details.is_object()) return true;
  const nlohmann::json data = details.value("/linkinfo/info_data"_json_pointer, nlohmann::json());
  if (!data.is_object()) return true;
  const long rate = data.value("/bittiming/bitrate"_json_pointer, 0L);
  if (rate != bitrate) {
    report.add("fail", subject,
               "bit rate " + std::to_string(rate) + " where the drives and can.bitrate use " +
                   std::to_string(bitrate),
               "sudo ip link set " + name + " down; sudo ip link set " + name +
                   " up type can bitrate " + std::to_string(bitrate));
  } else {
    report.add("ok", subject, "bit rate " + std::to_string(rate));
  }
  const long restart = data.value("restart_ms", 0L);
  if (restart == 0) {
    report.add("warn", subject, "restart-ms 0: after a bus-off the interface stays off",
               "sudo ip link set " + name +
                   " type can restart-ms 100 (if the adapter supports "
                   "it; else take the interface down and up)");
  } else {
    report.add("ok", subject, "restart-ms " + std::to_string(restart));
  }
  const std::string state = data.value("state", std::string());
  const long tx_errors = data.value("/berr_counter/tx"_json_pointer, 0L);
  const long rx_errors = data.value("/berr_counter/rx"_json_pointer, 0L);
  const std::string counters = "state " + state + ", error counters tx " +
                               std::to_string(tx_errors) + " rx " + std::to_string(rx_errors);
  if (state == "BUS-OFF") {
    report.add("fail", subject, counters,
               "check the wiring, the termination (120 Ω at each end) and the bit rate, then "
               "take the interface down and up");
  } else if (state == "ERROR-PASSIVE" || state == "ERROR-WARNING" || tx_errors + rx_errors > 0) {
    report.add("warn", subject, counters,
               "check the termination and the wiring; errors on a quiet bus mean a bad link");
  } else {
    report.add("ok", subject, counters);
  }
  return true;
}

bool brltty_running() {
  std::unique_ptr<DIR, int (*)(DIR*)> proc(::opendir("/proc"), ::closedir);
  if (!proc) return false;
  while (const dirent* entry = ::readdir(proc.get())) {
    if (entry->d_name[0] < '0' || entry->d_name[0] > '9') continue;
    if (read_text(std::string("/proc/") + entry->d_name + "/comm") == "brltty") return true;
  }
  return false;
}

bool check_usb_module(Report& report, const rs::InterfaceAddress& address) {
  const std::string subject = "module " + address.name;
  struct stat info {};
  if (::stat(address.name.c_str(), &info) != 0) {
    report.add("fail", subject, "no such device",
               "plug the module in and check its path (`ls -l /dev/serial/by-id/`)");
    return false;
  }
  if (::access(address.name.c_str(), R_OK | W_OK) != 0) {
    const group* owner = ::getgrgid(info.st_gid);
    const std::string group = owner ? owner->gr_name : std::to_string(info.st_gid);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", info.st_mode & 07777);
    report.add(
        "fail", subject,
        std::string("not readable and writable for you (mode ") + mode + ", group " + group + ")",
        "sudo usermod -aG " + group + " $USER, then log in again");
    return false;
  }
  report.add("ok", subject, "present and accessible, " + std::to_string(address.baud) + " baud");
  if (brltty_running()) {
    report.add("warn", subject, "brltty is running: it grabs CH340 serial devices like the module",
               "sudo apt remove brltty (unless you use a braille display)");
  }
  return true;
}

// A drive that answers no private frame: an MIT-protocol stop (the drive answers response 1 with
// the host's ID as the standard identifier and its own ID in byte 0) tells a drive switched to
// MIT from one that is not there.
bool answers_in_mit(can::CanBus& bus, rs::HostId host, rs::MotorId motor) {
  CanFrame stop;
  stop.extended = false;
  stop.id = motor;
  stop.data = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
  send_or_throw(bus, stop);
  const auto deadline = rt::now() + std::chrono::milliseconds(100);
  while (auto received = bus.receive(deadline)) {
    const CanFrame& frame = received->frame;
    if (!frame.extended && frame.id == host && frame.len == 8 && frame.data[0] == motor) {
      return true;
    }
  }
  return false;
}

struct MotorSeen {
  bool usable = false;  // one drive, in the private protocol, answering
  rs::Feedback status;
};

MotorSeen check_motor(Report& report, BusSession& session, const config::MotorConfig& motor) {
  MotorTalk& talk = session.talk();
  const auto id = static_cast<rs::MotorId>(motor.id);
  const std::string subject = "motor " + std::to_string(motor.id);
  const auto answers = talk.identify(id);
  if (answers.empty()) {
    if (answers_in_mit(session.bus(), talk.host(), id)) {
      char fix[160];
      std::snprintf(fix, sizeof fix,
                    "switch it back to the private protocol: cansend %s %03X#FFFFFFFFFFFF00FD, "
                    "then power-cycle it",
                    session.iface().c_str(), motor.id);
      report.add("fail", subject, "answers in the MIT protocol, not the private one", fix);
    } else {
      report.add("fail", subject,
                 "not found: no answer in the private or the MIT protocol (a CANopen drive, or "
                 "none at this ID)",
                 "check its power, wiring and termination, then `bytewristctl scan` for its ID "
                 "(a new drive is at 127)");
    }
    return {};
  }
  if (answers.size() > 1) {
    report.add("fail", subject, std::to_string(answers.size()) + " drives answer at this ID",
               "connect one of them at a time and give each its own ID with `bytewristctl "
               "set-id`, then `save`");
    return {};
  }
  report.add("ok", subject, "found (uid " + hex(answers.front().uid) + "), private protocol");
  const auto status = talk.stopped_status(id);
  if (!status) {
    report.add("fail", subject, "does not answer a stop", "power-cycle it and run doctor again");
    return {};
  }
  if (status->faults != 0) {
    report.add("fail", subject, "reports faults " + fault_names(status->faults).dump(),
               "find the cause (supply voltage, temperature, wiring), then power-cycle it");
  }
  char temperature[64];
  std::snprintf(temperature, sizeof temperature, "temperature %.1f °C", status->temperature);
  report.add(status->temperature > 80 ? "warn" : "ok", subject, temperature,
             status->temperature > 80 ? "let it cool down before running" : "");
  if (const auto mode = talk.read(id, rs::param::run_mode); mode && mode->ok && mode->value) {
    report.add("ok", subject,
               "run_mode " + param_value_text(*rs::find_param(rs::param::run_mode), mode->raw) +
                   " (the daemon sets 0 at start)");
  }
  if (const auto timeout = talk.read(id, rs::param::canTimeout);
      timeout && timeout->ok && timeout->value) {
    report.add("ok", subject,
               "canTimeout " +
                   param_value_text(*rs::find_param(rs::param::canTimeout), timeout->raw) +
                   " (the daemon writes its own at start)");
  }
  if (const auto version = read_version(talk, id)) {
    report.add("ok", subject, "firmware " + *version);
  } else {
    report.add("warn", subject, "no firmware version answer",
               "none needed to run; an old firmware may lack the query");
  }
  return {true, *status};
}

int run_doctor(const BusOptions& options, const CommonOptions& common, bool move) {
  Report report(common.json);
  const config::Config config = load_config_or_throw(common);
  const std::string iface = options.iface.empty() ? config.can.interface : options.iface;
  refuse_if_daemon_holds(iface, options.force, common);
  report.add("ok", "config " + config_path(common), "valid");
  auto address = rs::parse_interface_address(iface);
  if (!address) throw VerbError(kExitError, "--iface: " + address.error().message());
  const bool reachable = address->kind == rs::InterfaceAddress::Kind::socketcan
                             ? check_socketcan(report, address->name, config.can.bitrate)
                             : check_usb_module(report, *address);
  if (!reachable) return kExitError;

  BusOptions bus_options = options;
  bus_options.iface = iface;
  bus_options.force = true;  // checked above
  std::vector<int> ids;
  for (const auto& motor : config.motors) ids.push_back(motor.id);
  std::optional<BusSession> session;
  try {
    session.emplace(bus_options, common, ids, "", true);
  } catch (const VerbError& e) {
    report.add("fail", "interface " + iface, std::string("cannot be opened: ") + e.what(),
               "check the interface and your permissions");
    return kExitError;
  }
  std::vector<rs::Feedback> status;
  for (const auto& motor : config.motors) {
    const MotorSeen seen = check_motor(report, *session, motor);
    if (seen.usable) status.push_back(seen.status);
  }
  if (status.size() == config.motors.size()) {
    const PoseReading pose = pose_of(config, status);
    const bool home =
        pose.plausible &&
        std::hypot(pose.json["rpy"][0].get<double>(), pose.json["rpy"][1].get<double>()) < 0.05 &&
        std::abs(pose.json["rpy"][2].get<double>()) < 0.05;
    if (!pose.plausible) {
      report.add("fail", "zero", pose.text,
                 "put the wrist at its home pose, then `zero --id N --save` each motor or paste "
                 "`home-offsets` into the config");
    } else if (!home) {
      report.add("warn", "zero", pose.text + ", not home",
                 "if the wrist stands at home, its zeros are off: `zero --id N --save` each motor "
                 "or paste `home-offsets` into the config");
    } else {
      report.add("ok", "zero", pose.text + ": at home");
    }
    if (move) {
      session.reset();  // the sweep opens the bus itself
      const int swept = run_commission_check(iface, common);
      report.add(
          swept == 0 ? "ok" : "fail", "velocity scale",
          swept == 0 ? "agrees with the model's" : "the commission check failed",
          swept == 0 ? "" : "see the lines above; docs/commissioning.md, \"Velocity scale\"");
    }
  }
  return report.failed() ? kExitError : 0;
}

}  // namespace

void add_doctor_verb(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  auto options = std::make_shared<BusOptions>();
  auto move = std::make_shared<bool>(false);
  CLI::App* doctor = app.add_subcommand(
      "doctor", "check the bus and every configured motor; say what to do about each finding");
  add_bus_options(doctor, common, *options, false);
  doctor->add_flag("--move", *move,
                   "also sweep each motor a little to check its velocity scale (commission)");
  doctor->callback([&common, run, options, move] {
    run([&common, options, move] { return run_doctor(*options, common, *move); });
  });
}

}  // namespace bytewrist::ctl
