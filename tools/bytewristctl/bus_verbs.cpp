// bytewristctl: the bus verbs, for the daemon stopped and the motors on a CAN interface directly.
//   scan --iface IF   a device-ID request to every ID 0..127, paced; lists the motors that answer
//   zero --iface IF --id N [--yes]   sets the mechanical zero of one motor at its current position
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/rt/clock.hpp"
#include "default_paths.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

namespace rs = robstride;
using std::chrono::milliseconds;

struct BusOptions {
  std::string iface;
  std::string host;  // empty = the config's can.host_id
  int reply_ms = 100;
};

void add_bus_options(CLI::App* verb, CommonOptions& common, BusOptions& options) {
  verb->add_option("--iface", options.iface, "CAN interface (e.g. can0, vcan0)")->required();
  verb->add_option("--host", options.host, "host ID, 0..255 (default: the config's can.host_id)");
  verb->add_option("--config", common.config_path, "configuration for the host ID");
  verb->add_flag("--json", common.json, "one JSON object per line");
}

rs::HostId host_id(const BusOptions& options, const CommonOptions& common) {
  if (!options.host.empty()) {
    std::size_t used = 0;
    int value = -1;
    try {
      value = std::stoi(options.host, &used, 0);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != options.host.size() || value < 0 || value > 255) {
      throw VerbError(kExitError, "--host '" + options.host + "' is not an ID 0..255");
    }
    return static_cast<rs::HostId>(value);
  }
  const std::string path = config_path(common);
  auto config = config::load_config_file(path);
  if (!config) {
    throw VerbError(kExitConfig, path + ": " + config.error().what() + " (or give --host ID)");
  }
  return static_cast<rs::HostId>(config->can.host_id);
}

can::SocketCanBus open_bus(const std::string& iface, std::vector<can::CanFilter> filters) {
  can::SocketCanOptions options;
  options.interface = iface;
  options.filters = std::move(filters);
  auto bus = can::SocketCanBus::open(options);
  if (!bus) throw VerbError(kExitError, bus.error().message);
  return std::move(*bus);
}

void send_or_throw(can::CanBus& bus, const CanFrame& frame) {
  // A full transmit queue drains in microseconds at 1 Mbit/s: retry briefly before giving up.
  for (int attempt = 0;; ++attempt) {
    auto sent = bus.send(frame);
    if (sent) return;
    if (sent.error() != can::SendError::queue_full || attempt == 50) {
      throw VerbError(kExitError,
                      std::string("cannot send: ") + std::string(can::to_string(sent.error())));
    }
    std::this_thread::sleep_for(milliseconds(1));
  }
}

std::string hex(const rs::DeviceUid& uid) {
  std::string text;
  char byte[3];
  for (std::uint8_t b : uid) {
    std::snprintf(byte, sizeof byte, "%02X", b);
    text += byte;
  }
  return text;
}

nlohmann::json fault_names(std::uint8_t faults) {
  nlohmann::json names = nlohmann::json::array();
  rs::for_each_bit_name(rs::status_fault_names(), faults,
                        [&names](std::string_view name) { names.push_back(std::string(name)); });
  return names;
}

int run_scan(const BusOptions& options, const CommonOptions& common, int pace_ms) {
  const rs::HostId host = host_id(options, common);
  auto bus = open_bus(options.iface, can::robstride_any_motor_filters(host));
  const rs::ModelRanges ranges = *rs::find_model("RS05");  // type 0 carries no scaled values
  std::map<int, rs::DeviceUid> found;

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
        found.emplace(reply->motor, reply->uid);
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

bool confirmed(int id) {
  std::fprintf(stderr, "Set the mechanical zero of motor %d at its current position? [y/N] ", id);
  std::string answer;
  if (!std::getline(std::cin, answer)) return false;
  return answer == "y" || answer == "Y" || answer == "yes";
}

// The model of motor `id`: --model if given, else the config's model of that motor, else RS05.
std::string model_of(int id, const std::string& given, const CommonOptions& common) {
  if (!given.empty()) return given;
  if (auto config = config::load_config_file(config_path(common))) {
    for (const auto& motor : config->motors) {
      if (motor.id == id) return motor.model;
    }
  }
  return "RS05";
}

int run_zero(const BusOptions& options, const CommonOptions& common, int id, bool yes,
             const std::string& model_option) {
  auto model = rs::find_model(model_of(id, model_option, common));
  if (!model) throw VerbError(kExitError, "--model: " + std::string(model.error().message()));
  if (!yes) {
    if (!::isatty(STDIN_FILENO)) {
      throw VerbError(kExitError,
                      "refusing to set a zero without confirmation: no terminal; pass --yes");
    }
    if (!confirmed(id)) throw VerbError(kExitError, "not confirmed; nothing sent");
  }
  const rs::HostId host = host_id(options, common);
  const int motors[] = {id};
  auto bus = open_bus(options.iface, can::robstride_host_filters(host, motors));
  send_or_throw(bus, rs::encode_set_zero(host, static_cast<rs::MotorId>(id)));

  const rs::BusMotor expected[] = {{static_cast<rs::MotorId>(id), *model}};
  const auto deadline = rt::now() + milliseconds(options.reply_ms);
  for (;;) {
    auto received = bus.receive(deadline);
    if (!received) {
      throw VerbError(kExitError, "motor " + std::to_string(id) + " did not answer the set-zero (" +
                                      std::string(can::to_string(received.error())) + ")");
    }
    auto message = rs::decode_reply(received->frame, host, expected);
    if (!message) continue;
    const auto* status = std::get_if<rs::Feedback>(&*message);
    if (!status || status->motor != id) continue;
    const nlohmann::json faults = fault_names(status->faults);
    if (common.json) {
      std::cout << nlohmann::json{{"id", id},
                                  {"zeroed", true},
                                  {"mode", std::string(rs::mode_name(status->mode))},
                                  {"position", status->position},
                                  {"faults", faults}}
                       .dump()
                << "\n";
    } else {
      std::printf("motor %d: zero set; mode %s, position %.4f rad, faults %s\n", id,
                  std::string(rs::mode_name(status->mode)).c_str(), status->position,
                  faults.empty() ? "none" : faults.dump().c_str());
    }
    return 0;
  }
}

}  // namespace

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

  auto zero_options = std::make_shared<BusOptions>();
  auto id = std::make_shared<int>(-1);
  auto yes = std::make_shared<bool>(false);
  auto model = std::make_shared<std::string>();
  CLI::App* zero = app.add_subcommand("zero", "set a motor's mechanical zero at its position");
  add_bus_options(zero, common, *zero_options);
  zero->add_option("--id", *id, "motor CAN ID")->required()->check(CLI::Range(0, 127));
  zero->add_flag("--yes", *yes, "do not ask for confirmation");
  zero->add_option("--model", *model,
                   "model, for the scaling of the reply (default: the config's, else RS05)");
  zero->add_option("--timeout", zero_options->reply_ms, "milliseconds to wait for the reply")
      ->check(CLI::Range(1, 60000));
  zero->callback([&common, run, zero_options, id, yes, model] {
    run([&common, zero_options, id, yes, model] {
      return run_zero(*zero_options, common, *id, *yes, *model);
    });
  });
}

}  // namespace bytewrist::ctl
