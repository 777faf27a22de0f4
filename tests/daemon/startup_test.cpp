#include "bytewrist/daemon/startup.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string_view>
#include <vector>

#include "bytewrist/config/controller_settings.hpp"
#include "loop/emulated_motors.hpp"
#include "loop/loop_rig.hpp"

namespace bytewrist::daemon {
namespace {

// Start-up waits for each reply on the bus with a deadline it takes from the clock. This bus stands
// between it and the socketpair bus so that the waiting happens in injected time instead: a receive
// that finds nothing lets the emulated drives run on to their next frame, at most the start-up
// timeout past the last request, and then times out. So a silent motor costs no real time, no
// thread serves the drives, and every run sees the same frames at the same injected times. The
// frames themselves go through the socketpair bus.
class InjectedTimeBus final : public can::CanBus {
 public:
  InjectedTimeBus(can::CanBus& bus, loop::testing::EmulatedMotors& motors, MonotonicTime now,
                  const double& timeout)
      : bus_(bus), motors_(motors), timeout_(timeout), now_(now), give_up_(now) {}

  Status<can::SendError> send(const CanFrame& frame) override {
    auto sent = bus_.send(frame);
    for (const CanFrame& f : motors_.receive_sent(now_)) sent_.push_back(f);
    give_up_ = now_ + std::chrono::duration_cast<MonotonicClock::duration>(
                          std::chrono::duration<double>(timeout_));
    return sent;
  }

  // The deadline, taken from the clock, is replaced by the injected one set at the last send.
  Expected<can::ReceivedFrame, can::ReceiveError> receive(MonotonicTime) override {
    for (;;) {
      auto received = bus_.receive(MonotonicTime{});  // in the past: polls once
      if (received || received.error() != can::ReceiveError::timed_out || now_ >= give_up_) {
        return received;
      }
      now_ = std::min(motors_.next_wake(now_), give_up_);
      motors_.send_due(now_);
    }
  }

  int fd() const override { return bus_.fd(); }
  can::BusState state() const override { return bus_.state(); }
  const can::BusCounters& counters() const override { return bus_.counters(); }

  MonotonicTime now() const { return now_; }
  const std::vector<CanFrame>& sent() const { return sent_; }

 private:
  can::CanBus& bus_;
  loop::testing::EmulatedMotors& motors_;
  const double& timeout_;  // s, the config's start-up timeout
  MonotonicTime now_;
  MonotonicTime give_up_;
  std::vector<CanFrame> sent_;  // every frame start-up sent, in order
};

struct StartupRig {
  static constexpr MonotonicTime kStart = MonotonicTime{} + std::chrono::seconds(1);

  StartupRig()
      : config(loop::testing::rig_config()),
        pair(can::SocketPair::create().value()),
        controller(*control::Controller::create(config::controller_settings(config))),
        motors(pair.peer, config, kStart),
        bus(pair.bus, motors, kStart, config.timeouts.startup) {
    config.timeouts.startup = 0.2;
  }

  // One bytewrist-emu injection line at the rig's time, e.g. "silent 3".
  void inject(std::string_view line) { motors.inject(line, bus.now()); }
  void place(const std::array<double, 3>& positions) {
    for (int i = 0; i < 3; ++i) motors.place(i, positions[i], bus.now());
  }

  config::Config config;
  can::SocketPair pair;
  control::Controller controller;
  loop::testing::EmulatedMotors motors;
  InjectedTimeBus bus;
};

TEST(StartUp, FindsEveryMotorAndMeasuresThePose) {
  StartupRig rig;
  rig.place({0.2, 0.0, 0.0});
  const auto report = start_up_motors(rig.bus, rig.config, rig.controller);
  ASSERT_TRUE(report) << report.error().message();
  EXPECT_NEAR(report->motors[0].position, 0.2, 1e-3);
  EXPECT_NEAR(report->rpy[2], 0.2, 1e-3);  // motor 1 alone turns every linkage: a yaw
  EXPECT_TRUE(rig.controller.measured().has_value());
}

TEST(StartUp, WritesOperationControlAndTheCanTimeoutToEveryMotorWhileStopped) {
  StartupRig rig;
  rig.config.timeouts.motor_can_timeout = 0.1;
  ASSERT_TRUE(start_up_motors(rig.bus, rig.config, rig.controller));
  for (int motor = 1; motor <= 3; ++motor) {
    bool stopped = false, run_mode = false, can_timeout = false;
    for (const CanFrame& f : rig.bus.sent()) {
      const auto m = loop::testing::decode_request_of(f, motor);
      if (!m) continue;
      if (std::holds_alternative<robstride::Stop>(*m)) stopped = true;
      if (const auto* w = std::get_if<robstride::WriteParam>(&*m)) {
        EXPECT_TRUE(stopped) << "a parameter written before the stop";
        if (w->index == robstride::param::run_mode)
          run_mode = std::get<std::uint8_t>(*w->value) == 0;
        if (w->index == robstride::param::canTimeout)
          can_timeout = std::get<std::uint32_t>(*w->value) == 2000;
      }
      EXPECT_FALSE(std::holds_alternative<robstride::Enable>(*m)) << "start-up enabled a motor";
    }
    EXPECT_TRUE(run_mode) << "motor " << motor;
    EXPECT_TRUE(can_timeout) << "motor " << motor;
  }
}

TEST(StartUp, RefusesWithTheMissingMotorNamed) {
  StartupRig rig;
  rig.inject("silent 3");
  const auto report = start_up_motors(rig.bus, rig.config, rig.controller);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, StartupErrc::kNoDeviceId);
  EXPECT_EQ(report.error().stage, 2);
  EXPECT_NE(report.error().message().find("motor 3 (id 3) did not answer the device-ID request"),
            std::string::npos)
      << report.error().message();
}

TEST(StartUp, SaysTheBusFailedRatherThanThatTheMotorIsMissing) {
  StartupRig rig;
  rig.pair.peer.disconnect();  // the interface is gone before the first request
  const auto report = start_up_motors(rig.bus, rig.config, rig.controller);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, StartupErrc::kSendFailed);
  EXPECT_EQ(report.error().send_error, can::SendError::interface_down);
  EXPECT_EQ(report.error().message().find("did not answer"), std::string::npos)
      << report.error().message();
}

TEST(StartUp, RefusesAMotorReportingFaults) {
  StartupRig rig;
  rig.inject("fault 2 under_voltage");
  const auto report = start_up_motors(rig.bus, rig.config, rig.controller);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, StartupErrc::kMotorFaults);
  EXPECT_EQ(report.error().stage, 1);
  EXPECT_NE(report.error().message().find("under_voltage"), std::string::npos)
      << report.error().message();
}

TEST(StartUp, RefusesAnImplausibleMeasuredPose) {
  StartupRig rig;
  // Motor positions of a reachable pose tilted 0.77 rad: beyond the limit (and its tolerance).
  const auto kinematics = kinematics::Kinematics::create(kinematics::Geometry{}, 0.05);
  const Eigen::Vector3d motor = kinematics::ActuationMap::nested().motor_from_theta(
      kinematics->inverse(Eigen::Vector3d(0.77, 0, 0))->theta);
  rig.place({motor[0], motor[1], motor[2]});
  const auto report = start_up_motors(rig.bus, rig.config, rig.controller);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, StartupErrc::kImplausiblePose);
  EXPECT_EQ(report.error().plausibility.code, control::PlausibilityErrc::kOutsideWorkspace);
  EXPECT_NE(report.error().message().find("implausible measured pose"), std::string::npos)
      << report.error().message();
}

}  // namespace
}  // namespace bytewrist::daemon
