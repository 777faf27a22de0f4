// Test rig: the real ControlLoop on a socketpair bus with FakeMotors at the far end, driven cycle
// by cycle with an injected monotonic time.
#pragma once

#include <gtest/gtest.h>

#include <future>
#include <memory>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/loop/control_loop.hpp"
#include "loop/fake_motors.hpp"

namespace bytewrist::loop::testing {

inline config::Config rig_config() {
  config::Config config;
  for (int i = 0; i < 3; ++i) {
    config.motors[i].id = i + 1;
    config.motors[i].kp = 20.0;
    config.motors[i].kd = 0.4;
  }
  return config;
}

struct LoopRig {
  static constexpr std::int64_t kPeriod = 2'000'000;  // 500 Hz

  explicit LoopRig(const std::array<double, 3>& start_positions = {0, 0, 0})
      : config(rig_config()),
        pair(can::SocketPair::create().value()),
        controller(*control::Controller::create(config::controller_settings(config))),
        motors(pair.peer, config) {
    motors.position = start_positions;
    EXPECT_TRUE(controller.measure(
        Eigen::Vector3d(start_positions[0], start_positions[1], start_positions[2])));
    loop = std::make_unique<ControlLoop>(config, controller, pair.bus, channels, &recorder);
    loop->begin(now);
  }

  // One cycle, then the motors answer; returns what the loop sent.
  std::vector<CanFrame> step() {
    now += kPeriod;
    loop->cycle(now);
    return motors.answer_all();
  }

  void run(int cycles) {
    for (int i = 0; i < cycles; ++i) step();
  }

  // Posts a request the way the socket thread does and cycles until the loop answers.
  RequestResult request(control::Request r) {
    auto answer = std::async(std::launch::async, [&] { return channels.requests.submit(r, 5000); });
    while (answer.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready) step();
    auto result = answer.get();
    EXPECT_TRUE(result.has_value());
    return result.value_or(RequestResult{});
  }

  LoopSnapshot snapshot() const { return channels.snapshot.load(); }

  config::Config config;
  can::SocketPair pair;
  control::Controller controller;
  LoopChannels channels;
  FlightRecorder recorder{1000};
  FakeMotors motors;
  std::unique_ptr<ControlLoop> loop;
  std::int64_t now = 1'000'000'000;
};

inline std::optional<robstride::Message> decode_request_of(const CanFrame& frame, int motor) {
  auto message = robstride::decode_request(frame, static_cast<robstride::MotorId>(motor),
                                           *robstride::find_model("RS05"));
  if (!message) return std::nullopt;
  return *message;
}

}  // namespace bytewrist::loop::testing
