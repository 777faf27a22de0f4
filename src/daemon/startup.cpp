#include "bytewrist/daemon/startup.hpp"

#include <functional>
#include <optional>
#include <variant>

#include "bytewrist/config/loop_settings.hpp"
#include "bytewrist/robstride/faults.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::daemon {

namespace {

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

  // Sends `frame` and waits up to timeouts.startup for a reply that `match` accepts. Without one,
  // bus_failure() says whether the bus was to blame rather than the motor.
  std::optional<robstride::Message> ask(const CanFrame& frame, const Match& match) {
    send_error_.reset();
    receive_error_.reset();
    if (auto sent = bus_.send(frame); !sent) {
      send_error_ = sent.error();
      return std::nullopt;
    }
    const auto deadline = rt::now() + std::chrono::duration_cast<MonotonicClock::duration>(
                                          std::chrono::duration<double>(config_.timeouts.startup));
    while (true) {
      auto received = bus_.receive(deadline);
      if (!received) {
        if (received.error() != can::ReceiveError::timed_out) receive_error_ = received.error();
        return std::nullopt;
      }
      if (received->frame.from_this_host) {  // never a drive's reply
        ++local_ignored_;
        continue;
      }
      auto message = robstride::decode_reply(received->frame, host_, motors_);
      if (message && match(*message)) return *message;
    }
  }

  // Turns "no reply" into the bus's own error when the last ask() failed on the bus.
  StartupError bus_failure(StartupError error) const {
    if (send_error_) {
      error.code = StartupErrc::kSendFailed;
      error.send_error = *send_error_;
    } else if (receive_error_) {
      error.code = StartupErrc::kReceiveFailed;
      error.receive_error = *receive_error_;
    }
    error.local_frames_ignored = local_ignored_;
    return error;
  }

  robstride::HostId host() const { return host_; }
  const robstride::BusMotor& motor(int i) const { return motors_[i]; }

 private:
  can::CanBus& bus_;
  const config::Config& config_;
  std::array<robstride::BusMotor, 3> motors_{};
  robstride::HostId host_ = robstride::kDefaultHostId;
  std::optional<can::SendError> send_error_;
  std::optional<can::ReceiveError> receive_error_;
  int local_ignored_ = 0;  // frames sent from this computer, not taken as replies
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

}  // namespace

std::string StartupError::message() const {
  std::string text = [&]() -> std::string {
    const std::string who = name_of(stage, motor_id);
    const std::string within = " within " + std::to_string(timeout) + " s";
    switch (code) {
      case StartupErrc::kNoDeviceId:
        return who + " did not answer the device-ID request (type 0)" + within + " on " +
               interface + ": missing, unpowered or on another ID";
      case StartupErrc::kNoParameterRead:
        return who +
               " answers the device-ID request but not a private-protocol parameter read of " +
               "run_mode (type 17)" + within + ": is it set to the MIT or CANopen protocol?";
      case StartupErrc::kNoStopReply:
        return who + " did not answer the stop frame (type 4)" + within;
      case StartupErrc::kSettingNotConfirmed:
        return who + " did not confirm " + robstride::describe(setting) +
               " (written, then read back)" + within;
      case StartupErrc::kMotorFaults:
        return who +
               " reports faults: " + robstride::bit_names(robstride::status_fault_names(), value);
      case StartupErrc::kStillRunning:
        return who + " is still in run mode after the stop frame";
      case StartupErrc::kImplausiblePose:
        return "implausible measured pose at start-up: " + plausibility.message() +
               "; refusing to enable";
      case StartupErrc::kSendFailed:
        return who + ": cannot send to it on " + interface + ": " +
               std::string(can::to_string(send_error));
      case StartupErrc::kReceiveFailed:
        return who + ": receiving its reply on " + interface +
               " failed: " + std::string(can::to_string(receive_error));
    }
    return "start-up failed";
  }();
  if (local_frames_ignored > 0) {
    text += "; " + std::to_string(local_frames_ignored) +
            " frame(s) that programs on this computer sent were not taken as replies "
            "(can.local_frames: foreign; trusted is for vcan or an emulator on this computer)";
  }
  return text;
}

Expected<StartupReport, StartupError> start_up_motors(can::CanBus& bus,
                                                      const config::Config& config,
                                                      control::Controller& controller) {
  Session session(bus, config);
  StartupReport report;
  for (int i = 0; i < 3; ++i) {
    const robstride::MotorId id = session.motor(i).id;
    const auto failure = [&](StartupErrc code, std::uint32_t value = 0) {
      return unexpected(session.bus_failure(StartupError{.code = code,
                                                         .stage = i,
                                                         .motor_id = id,
                                                         .interface = config.can.interface,
                                                         .timeout = config.timeouts.startup,
                                                         .value = value}));
    };
    StartedMotor& started = report.motors[i];
    started.id = id;

    auto found = session.ask(robstride::encode_device_id_request(session.host(), id),
                             [id](const robstride::Message& m) {
                               const auto* r = std::get_if<robstride::DeviceIdReply>(&m);
                               return r && r->motor == id;
                             });
    if (!found) return failure(StartupErrc::kNoDeviceId);

    auto mode =
        session.ask(robstride::encode_read_param(session.host(), id, robstride::param::run_mode),
                    [id](const robstride::Message& m) {
                      const auto* r = std::get_if<robstride::ReadParamReply>(&m);
                      return r && r->motor == id && r->index == robstride::param::run_mode;
                    });
    const auto* mode_reply = mode ? std::get_if<robstride::ReadParamReply>(&*mode) : nullptr;
    if (!mode_reply || !mode_reply->ok || !mode_reply->value) {
      return failure(StartupErrc::kNoParameterRead);
    }
    if (const auto* v = std::get_if<std::uint8_t>(&*mode_reply->value))
      started.run_mode_before = *v;

    if (!session.ask(robstride::encode_stop(session.host(), id), feedback_from(id))) {
      return failure(StartupErrc::kNoStopReply);
    }
    std::optional<robstride::Message> status;
    for (const robstride::DriveSetting& setting : config::drive_setup_of(config, i)) {
      const auto unconfirmed = [&] {
        auto error = failure(StartupErrc::kSettingNotConfirmed);
        error.error.setting = setting;
        return error;
      };
      auto write = robstride::encode_write_param(session.host(), id, setting.index, setting.value);
      status.reset();
      if (write) status = session.ask(*write, feedback_from(id));
      if (!status) return unconfirmed();
      auto read = session.ask(robstride::encode_read_param(session.host(), id, setting.index),
                              [id, &setting](const robstride::Message& m) {
                                const auto* r = std::get_if<robstride::ReadParamReply>(&m);
                                return r && r->motor == id && r->index == setting.index;
                              });
      const auto* read_back = read ? std::get_if<robstride::ReadParamReply>(&*read) : nullptr;
      if (!read_back || !robstride::confirms(setting, *read_back)) return unconfirmed();
    }
    const auto& fb = std::get<robstride::Feedback>(*status);
    if (fb.faults != 0) return failure(StartupErrc::kMotorFaults, fb.faults);
    if (fb.mode == robstride::MotorMode::run) return failure(StartupErrc::kStillRunning);
    started.position = fb.position;
  }

  const Eigen::Vector3d positions(report.motors[0].position, report.motors[1].position,
                                  report.motors[2].position);
  auto pose = controller.measure(positions);
  if (!pose) {
    return unexpected(
        StartupError{.code = StartupErrc::kImplausiblePose, .plausibility = pose.error()});
  }
  report.rpy = pose->fk.rpy;
  return report;
}

}  // namespace bytewrist::daemon
