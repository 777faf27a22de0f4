#include "bytewrist/daemon/startup.hpp"

#include <cmath>
#include <functional>
#include <optional>
#include <variant>

#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::daemon {

namespace {

constexpr std::uint16_t kRunModeIndex = 0x7005;
constexpr std::uint16_t kCanTimeoutIndex = 0x7028;

using Match = std::function<bool(const robstride::Message&)>;

class Session {
 public:
  Session(can::CanBus& bus, const config::Config& config) : bus_(bus), config_(config) {
    for (int i = 0; i < 3; ++i) {
      motors_[i].id = static_cast<robstride::MotorId>(config.motors[i].id);
      motors_[i].ranges = *robstride::find_model(config.motors[i].model);
    }
    host_ = static_cast<robstride::HostId>(config.can.host_id);
  }

  // Sends `frame` and waits up to timeouts.startup for a reply that `match` accepts.
  std::optional<robstride::Message> ask(const CanFrame& frame, const Match& match) {
    if (!bus_.send(frame)) return std::nullopt;
    const auto deadline =
        MonotonicClock::now() + std::chrono::duration_cast<MonotonicClock::duration>(
                                    std::chrono::duration<double>(config_.timeouts.startup));
    while (true) {
      auto received = bus_.receive(deadline);
      if (!received) return std::nullopt;
      auto message = robstride::decode_reply(received->frame, host_, motors_);
      if (message && match(*message)) return *message;
    }
  }

  robstride::HostId host() const { return host_; }
  const robstride::BusMotor& motor(int i) const { return motors_[i]; }

 private:
  can::CanBus& bus_;
  const config::Config& config_;
  std::array<robstride::BusMotor, 3> motors_{};
  robstride::HostId host_ = robstride::kDefaultHostId;
};

std::string name_of(int stage, int id) {
  return "motor " + std::to_string(stage + 1) + " (id " + std::to_string(id) + ")";
}

Match feedback_from(robstride::MotorId id) {
  return [id](const robstride::Message& m) {
    const auto* fb = std::get_if<robstride::Feedback>(&m);
    return fb && fb->motor == id;
  };
}

std::string fault_names(std::uint8_t bits) {
  std::string out;
  for (int b = 0; b < 8; ++b) {
    if (bits & (1u << b)) {
      if (!out.empty()) out += ",";
      out += robstride::bit_name(robstride::status_fault_names(), 1u << b);
    }
  }
  return out;
}

}  // namespace

std::uint32_t can_timeout_ticks(double seconds) {
  const double ticks = std::round(seconds / 50e-6);
  return ticks < 1.0 ? 1u : static_cast<std::uint32_t>(ticks);
}

Expected<StartupReport, StartupError> start_up_motors(can::CanBus& bus,
                                                      const config::Config& config,
                                                      control::Controller& controller) {
  Session session(bus, config);
  StartupReport report;
  const std::string within = " within " + std::to_string(config.timeouts.startup) + " s";
  for (int i = 0; i < 3; ++i) {
    const robstride::MotorId id = session.motor(i).id;
    const std::string who = name_of(i, id);
    StartedMotor& started = report.motors[i];
    started.id = id;

    auto found = session.ask(robstride::encode_device_id_request(session.host(), id),
                             [id](const robstride::Message& m) {
                               const auto* r = std::get_if<robstride::DeviceIdReply>(&m);
                               return r && r->motor == id;
                             });
    if (!found) {
      return unexpected(StartupError{who + " did not answer the device-ID request (type 0)" +
                                     within + " on " + config.can.interface +
                                     ": missing, unpowered or on another ID"});
    }

    auto mode = session.ask(robstride::encode_read_param(session.host(), id, kRunModeIndex),
                            [id](const robstride::Message& m) {
                              const auto* r = std::get_if<robstride::ReadParamReply>(&m);
                              return r && r->motor == id && r->index == kRunModeIndex;
                            });
    const auto* mode_reply = mode ? std::get_if<robstride::ReadParamReply>(&*mode) : nullptr;
    if (!mode_reply || !mode_reply->ok || !mode_reply->value) {
      return unexpected(StartupError{who + " answers the device-ID request but not a private-" +
                                     "protocol parameter read of run_mode (type 17)" + within +
                                     ": is it set to the MIT or CANopen protocol?"});
    }
    if (const auto* v = std::get_if<std::uint8_t>(&*mode_reply->value))
      started.run_mode_before = *v;

    if (!session.ask(robstride::encode_stop(session.host(), id), feedback_from(id))) {
      return unexpected(StartupError{who + " did not answer the stop frame (type 4)" + within});
    }
    auto run_mode = robstride::encode_write_param(session.host(), id, kRunModeIndex,
                                                  robstride::ParamValue{std::uint8_t{0}});
    if (!run_mode || !session.ask(*run_mode, feedback_from(id))) {
      return unexpected(
          StartupError{who + " did not confirm run_mode = 0 (operation control)" + within});
    }
    const std::uint32_t ticks = can_timeout_ticks(config.timeouts.motor_can_timeout);
    auto timeout = robstride::encode_write_param(session.host(), id, kCanTimeoutIndex,
                                                 robstride::ParamValue{ticks});
    auto status = timeout ? session.ask(*timeout, feedback_from(id)) : std::nullopt;
    if (!status) {
      return unexpected(StartupError{
          who + " did not confirm canTimeout = " + std::to_string(ticks) + " (0x7028)" + within});
    }
    const auto& fb = std::get<robstride::Feedback>(*status);
    if (fb.faults != 0) {
      return unexpected(StartupError{who + " reports faults: " + fault_names(fb.faults)});
    }
    if (fb.mode == robstride::MotorMode::run) {
      return unexpected(StartupError{who + " is still in run mode after the stop frame"});
    }
    started.position = fb.position;
  }

  const Eigen::Vector3d positions(report.motors[0].position, report.motors[1].position,
                                  report.motors[2].position);
  auto pose = controller.measure(positions);
  if (!pose) {
    return unexpected(StartupError{"implausible measured pose at start-up: " +
                                   pose.error().message() + "; refusing to enable"});
  }
  report.rpy = pose->fk.rpy;
  return report;
}

}  // namespace bytewrist::daemon
