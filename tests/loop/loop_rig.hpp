// Test rig: the real ControlLoop on a socketpair bus, driven cycle by cycle with an injected
// monotonic time, with the emulator library's drives (EmulatedMotors) at the far end advanced to
// that same time.
//
// Nothing here sleeps, starts a thread or takes a time from the clock (the bus calls get deadlines
// in the past, so they never wait): the loop, the drives and the requests move only when the test
// steps them, so every run sees the same frames at the same injected times and a test's outcome
// never depends on the machine's load or the scheduler.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string_view>

#include "bytewrist/loop/assembly.hpp"
#include "loop/emulated_motors.hpp"

namespace bytewrist::loop::testing {

inline config::Config rig_config() {
  config::Config config;
  for (int i = 0; i < 3; ++i) {
    config.motors[i].id = i + 1;
    config.motors[i].kp = 20.0;
    config.motors[i].kd = 0.4;
  }
  config.recorder.seconds = 2.0;  // 1000 samples at 500 Hz
  return config;
}

struct LoopRig {
  static constexpr std::chrono::nanoseconds kPeriod{2'000'000};  // 500 Hz
  // A request the loop has not answered after this many cycles (5 s) has failed.
  static constexpr int kRequestCycles = 2500;
  // An accepted enable is done within this many cycles: the drives' setup written and read back
  // (a cycle each of three writes and three reads, the replies a cycle later), the enable frames,
  // their run-mode replies.
  static constexpr int kEnableCycles = 12;

  explicit LoopRig(const std::array<double, 3>& start_positions = {0, 0, 0})
      : LoopRig(rig_config(), start_positions) {}
  // With a config of the test's own (e.g. zero offsets) instead of rig_config().
  LoopRig(const config::Config& rig, const std::array<double, 3>& start_positions)
      : config(rig),
        pair(can::SocketPair::create().value()),
        wrist(assemble(config, pair.bus).value()),
        controller(wrist->controller),
        channels(wrist->channels),
        recorder(wrist->recorder),
        loop(&wrist->loop),
        motors(pair.peer, config, now) {
    for (int i = 0; i < 3; ++i) motors.place(i, start_positions[i], now);
    EXPECT_TRUE(controller.measure(
        Eigen::Vector3d(start_positions[0], start_positions[1], start_positions[2])));
    loop->begin(now);
  }

  // One cycle; returns what the loop sent. The replies due by the cycle's time are on the wire
  // when it reads, and the drives see its frames at its time.
  std::vector<CanFrame> step() {
    now += kPeriod;
    deliver_replies();
    loop->cycle(now);
    return take_sent();
  }
  void deliver_replies() { motors.send_due(now); }
  std::vector<CanFrame> take_sent() { return motors.receive_sent(now); }

  void run(int cycles) {
    for (int i = 0; i < cycles; ++i) step();
  }

  // Posts a request (submit() without its wait) and cycles until the loop answers.
  RequestResult request(control::Request r) {
    const std::uint64_t sequence = channels.requests.post(r);
    for (int i = 0; i < kRequestCycles; ++i) {
      step();
      if (auto answer = channels.requests.answer_to(sequence)) return *answer;
    }
    ADD_FAILURE() << "the loop did not answer the request within " << kRequestCycles << " cycles";
    return RequestResult{};
  }

  // One bytewrist-emu injection line at the rig's time, e.g. "silent 2".
  void inject(std::string_view line) { motors.inject(line, now); }

  StatusRecord snapshot() const { return channels.snapshot.load(); }

  MonotonicTime now = MonotonicTime{} + std::chrono::seconds(1);
  config::Config config;
  can::SocketPair pair;
  std::unique_ptr<Assembly> wrist;  // the daemon's own assembly, over the socketpair
  control::Controller& controller;
  LoopChannels& channels;
  FlightRecorder& recorder;
  ControlLoop* loop;
  EmulatedMotors motors;
};

inline std::optional<robstride::Message> decode_request_of(const CanFrame& frame, int motor) {
  auto message = robstride::decode_request(frame, static_cast<robstride::MotorId>(motor),
                                           *robstride::find_model("RS05"));
  if (!message) return std::nullopt;
  return *message;
}

}  // namespace bytewrist::loop::testing
