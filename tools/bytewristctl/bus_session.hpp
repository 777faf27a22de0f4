// What every bus verb shares: its options (--iface, --host, --config, --json, --force), the
// interlock with a running bytewristd, and one request-reply exchange with one motor at a time.
#pragma once
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/can/bus.hpp"
#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {

inline constexpr int kExitDaemonHolds = 5;  // a bytewristd drives the motors on this interface

struct BusOptions {
  std::string iface;
  std::string host;  // empty = the config's can.host_id
  int reply_ms = 100;
  bool force = false;
};

// --iface (required unless `iface_required` is false), --host, --config, --json, --force.
void add_bus_options(CLI::App* verb, CommonOptions& common, BusOptions& options,
                     bool iface_required = true);
robstride::HostId host_id(const BusOptions& options, const CommonOptions& common);

// Refuses (exit 5, naming the daemon) while a bytewristd holds `iface`: its interface lock, or its
// socket answering for a config that names this interface. `--force` overrides.
void refuse_if_daemon_holds(const std::string& iface, bool force, const CommonOptions& common);

std::unique_ptr<can::CanBus> open_or_throw(const std::string& iface,
                                           std::vector<can::CanFilter> filters);
void send_or_throw(can::CanBus& bus, const CanFrame& frame);
nlohmann::json fault_names(std::uint8_t faults);
std::string hex(const robstride::DeviceUid& uid);
// The model of motor `id`: `given` if not empty, else the config's model of that motor, else RS05.
std::string model_of(int id, const std::string& given, const CommonOptions& common);
// Asks on stderr; false without a terminal or without a yes.
bool confirmed(const std::string& question);

// The bus verbs' conversation with motors: one host, the motors it expects (their models for the
// scaling), every reply decoded; frames from others are skipped.
class MotorTalk {
 public:
  MotorTalk(can::CanBus& bus, robstride::HostId host, std::vector<robstride::BusMotor> motors,
            int reply_ms)
      : bus_(bus), host_(host), motors_(std::move(motors)), reply_ms_(reply_ms) {}
  robstride::HostId host() const { return host_; }
  // Sends `frame` and returns the first reply from `motor` that `accept` takes, within the reply
  // time; empty if none came.
  template <class Reply>
  std::optional<Reply> ask(const CanFrame& frame, robstride::MotorId motor, int reply_ms = -1) {
    send_or_throw(bus_, frame);
    return next<Reply>(motor, reply_ms);
  }
  template <class Reply>
  std::optional<Reply> next(robstride::MotorId motor, int reply_ms = -1) {
    std::optional<Reply> found;
    receive_until(reply_ms < 0 ? reply_ms_ : reply_ms, [&](const robstride::Message& message) {
      const auto* reply = std::get_if<Reply>(&message);
      if (reply && robstride::motor_of(message) == motor) found = *reply;
      return found.has_value();
    });
    return found;
  }
  // Every message received within `ms`, until `done` returns true.
  void receive_until(int ms, const std::function<bool(const robstride::Message&)>& done);
  // A device-ID request to `motor`; every answer within the reply time (several: a shared ID).
  std::vector<robstride::DeviceIdReply> identify(robstride::MotorId motor, int wait_ms = -1);
  // A parameter read; empty on no answer, a reply with ok = false for an index the drive lacks.
  std::optional<robstride::ReadParamReply> read(robstride::MotorId motor, std::uint16_t index);
  // The status of a stopped motor (a stop frame is sent: nothing is enabled).
  std::optional<robstride::Feedback> stopped_status(robstride::MotorId motor);

 private:
  can::CanBus& bus_;
  robstride::HostId host_;
  std::vector<robstride::BusMotor> motors_;
  int reply_ms_;
};

// The bus of one bus verb: refuses while a daemon holds the interface (--iface, else the config's
// can.interface), opens it, and talks as --host (else the config's host ID) to `ids`, with their
// models from the config unless `model` is given; `mit_replies`: the MIT protocol's replies to the
// host (standard frames) are received too.
class BusSession {
 public:
  BusSession(const BusOptions& options, const CommonOptions& common, const std::vector<int>& ids,
             const std::string& model = "", bool mit_replies = false);
  can::CanBus& bus() { return *bus_; }
  MotorTalk& talk() { return *talk_; }
  const std::string& iface() const { return iface_; }

 private:
  std::string iface_;
  std::unique_ptr<can::CanBus> bus_;
  std::optional<MotorTalk> talk_;
};

}  // namespace bytewrist::ctl
