#include "bus_session.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "bytewrist/can/interface_lock.hpp"
#include "bytewrist/can/open_bus.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/ipc/client.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/rt/clock.hpp"
#include "default_paths.hpp"

namespace bytewrist::ctl {

namespace rs = robstride;
using std::chrono::milliseconds;

void add_bus_options(CLI::App* verb, CommonOptions& common, BusOptions& options,
                     bool iface_required) {
  auto* iface =
      verb->add_option("--iface", options.iface,
                       std::string("CAN interface (e.g. can0, vcan0, robstride-usb:/dev/ttyUSB0)") +
                           (iface_required ? "" : "; default: the config's can.interface"));
  if (iface_required) iface->required();
  verb->add_option("--host", options.host, "host ID, 0..255 (default: the config's can.host_id)");
  verb->add_option("--config", common.config_path, "configuration for the host ID");
  verb->add_flag("--json", common.json, "one JSON object per line");
  verb->add_flag("--force", options.force, "run even while a bytewristd holds the interface");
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

void refuse_if_daemon_holds(const std::string& iface, bool force, const CommonOptions& common) {
  if (force) return;
  const std::string advice =
      ": stop it first (systemctl stop bytewrist@WRIST), or pass --force if you are sure";
  if (auto holder = can::find_lock_holder(iface)) {
    throw VerbError(kExitDaemonHolds,
                    "bytewristd (pid " + std::to_string(holder->pid) +
                        (holder->socket.empty() ? "" : ", socket " + holder->socket) +
                        ") drives the motors on " + iface + advice);
  }
  // The second sign: the config's daemon answers on its socket and drives this interface.
  auto config = config::load_config_file(config_path(common));
  if (!config || config->can.interface != iface) return;
  const std::string socket = socket_path(common);
  if (ipc::Client::connect(socket)) {
    throw VerbError(kExitDaemonHolds,
                    "a bytewristd answers on " + socket + " for " + iface + advice);
  }
}

std::unique_ptr<can::CanBus> open_or_throw(const std::string& iface,
                                           std::vector<can::CanFilter> filters) {
  auto bus = can::open_bus(iface, std::move(filters));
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

std::string model_of(int id, const std::string& given, const CommonOptions& common) {
  if (!given.empty()) return given;
  const auto path = optional_config_path(common);
  if (!path) return "RS05";
  if (auto config = config::load_config_file(*path)) {
    for (const auto& motor : config->motors) {
      if (motor.id == id) return motor.model;
    }
  }
  return "RS05";
}

bool confirmed(const std::string& question) {
  if (!::isatty(STDIN_FILENO)) return false;
  std::fprintf(stderr, "%s [y/N] ", question.c_str());
  std::string answer;
  if (!std::getline(std::cin, answer)) return false;
  return answer == "y" || answer == "Y" || answer == "yes";
}

void MotorTalk::receive_until(int ms, const std::function<bool(const rs::Message&)>& done) {
  const auto deadline = rt::now() + milliseconds(ms);
  const rs::ModelRanges fallback = *rs::find_model("RS05");
  for (;;) {
    auto received = bus_.receive(deadline);
    if (!received) {
      if (received.error() == can::ReceiveError::interface_down) {
        throw VerbError(kExitError, "the CAN interface is down");
      }
      return;
    }
    // Every reply names its motor in identifier bits 15..8: decode with that motor's model.
    const rs::MotorId from = rs::split_id(received->frame.id).low();
    rs::BusMotor sender{from, fallback};
    for (const rs::BusMotor& motor : motors_) {
      if (motor.id == from) sender = motor;
    }
    auto message = rs::decode_reply(received->frame, host_, std::span(&sender, 1));
    if (message && done(*message)) return;
  }
}

std::vector<rs::DeviceIdReply> MotorTalk::identify(rs::MotorId motor, int wait_ms) {
  send_or_throw(bus_, rs::encode_device_id_request(host_, motor));
  std::vector<rs::DeviceIdReply> answers;
  receive_until(wait_ms < 0 ? reply_ms_ : wait_ms, [&](const rs::Message& message) {
    if (const auto* reply = std::get_if<rs::DeviceIdReply>(&message)) {
      if (reply->motor == motor) answers.push_back(*reply);
    }
    return false;
  });
  return answers;
}

std::optional<rs::ReadParamReply> MotorTalk::read(rs::MotorId motor, std::uint16_t index) {
  std::optional<rs::ReadParamReply> found;
  send_or_throw(bus_, rs::encode_read_param(host_, motor, index));
  receive_until(reply_ms_, [&](const rs::Message& message) {
    const auto* reply = std::get_if<rs::ReadParamReply>(&message);
    if (reply && reply->motor == motor && reply->index == index) found = *reply;
    return found.has_value();
  });
  return found;
}

std::optional<rs::Feedback> MotorTalk::stopped_status(rs::MotorId motor) {
  return ask<rs::Feedback>(rs::encode_stop(host_, motor), motor);
}

BusSession::BusSession(const BusOptions& options, const CommonOptions& common,
                       const std::vector<int>& ids, const std::string& model, bool mit_replies) {
  iface_ = options.iface;
  if (iface_.empty()) {
    auto config = config::load_config_file(config_path(common));
    if (!config) throw VerbError(kExitConfig, config_path(common) + ": " + config.error().what());
    iface_ = config->can.interface;
  }
  refuse_if_daemon_holds(iface_, options.force, common);
  const rs::HostId host = host_id(options, common);
  std::vector<rs::BusMotor> motors;
  for (int id : ids) {
    auto ranges = rs::find_model(model_of(id, model, common));
    if (!ranges) throw VerbError(kExitError, "--model: " + std::string(ranges.error().message()));
    motors.push_back({static_cast<rs::MotorId>(id), *ranges});
  }
  auto filters = can::robstride_any_motor_filters(host);
  if (mit_replies) filters.push_back({host, 0x7FF, false});
  bus_ = open_or_throw(iface_, std::move(filters));
  talk_.emplace(*bus_, host, std::move(motors), options.reply_ms);
}

}  // namespace bytewrist::ctl
