// Test helper: three RobStride drives at the far end of a socketpair bus, answering what the
// control loop sends (type 3 -> run, type 4 -> reset, type 1 -> run at the commanded position, the
// start-up requests too), with switches to fall silent or report faults.
#pragma once

#include <array>
#include <optional>
#include <variant>
#include <vector>

#include "bytewrist/can/socketpair_bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/robstride/protocol.hpp"

namespace bytewrist::loop::testing {

class FakeMotors {
 public:
  FakeMotors(can::SocketPairPeer& peer, const config::Config& config) : peer_(peer) {
    for (int i = 0; i < 3; ++i) {
      ids_[i] = static_cast<robstride::MotorId>(config.motors[i].id);
      ranges_[i] = *robstride::find_model(config.motors[i].model);
    }
  }

  // Answers every frame the loop has sent so far; returns the frames.
  std::vector<CanFrame> answer_all() {
    for (auto& [cycles, frame] : delayed_) {
      if (--cycles == 0) peer_.inject(frame);
    }
    std::erase_if(delayed_, [](const auto& d) { return d.first <= 0; });
    std::vector<CanFrame> sent;
    while (auto frame = peer_.next_sent(MonotonicClock::now())) {
      sent.push_back(*frame);
      answer(*frame);
    }
    return sent;
  }

  std::array<double, 3> position{};
  std::array<robstride::MotorMode, 3> mode{};
  std::array<bool, 3> silent{};
  std::array<std::uint8_t, 3> faults{};
  std::array<int, 3> delay{};  // status replies of a motor come this many answer_all() calls late

 private:
  void answer(const CanFrame& frame) {
    for (int i = 0; i < 3; ++i) {
      auto request = robstride::decode_request(frame, ids_[i], ranges_[i]);
      if (!request || silent[i]) continue;
      std::visit(
          [&](const auto& m) {
            using M = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<M, robstride::DeviceIdRequest>) {
              peer_.inject(robstride::encode_device_id_reply(ids_[i], {1, 2, 3, 4, 5, 6, 7, 8}));
              return;
            } else if constexpr (std::is_same_v<M, robstride::ReadParam>) {
              robstride::ReadParamReply reply;
              reply.motor = ids_[i];
              reply.index = m.index;
              peer_.inject(robstride::encode_read_param_reply(reply));
              return;
            } else {
              if constexpr (std::is_same_v<M, robstride::Enable>)
                mode[i] = robstride::MotorMode::run;
              if constexpr (std::is_same_v<M, robstride::Stop>) {
                mode[i] = robstride::MotorMode::reset;
                if (m.clear_fault) faults[i] = 0;
              }
              if constexpr (std::is_same_v<M, robstride::OperationControl>) {
                if (mode[i] == robstride::MotorMode::run) position[i] = m.command.position;
              }
              status(i);
            }
          },
          *request);
    }
  }

  void status(int i) {
    robstride::Feedback fb;
    fb.motor = ids_[i];
    fb.mode = mode[i];
    fb.faults = faults[i];
    fb.position = position[i];
    fb.temperature = 25.0;
    const CanFrame frame = robstride::encode_feedback(fb, ranges_[i])->frame;
    if (delay[i] > 0) {
      delayed_.emplace_back(delay[i], frame);
    } else {
      peer_.inject(frame);
    }
  }

  std::vector<std::pair<int, CanFrame>> delayed_;

  can::SocketPairPeer& peer_;
  std::array<robstride::MotorId, 3> ids_{};
  std::array<robstride::ModelRanges, 3> ranges_{};
};

}  // namespace bytewrist::loop::testing
