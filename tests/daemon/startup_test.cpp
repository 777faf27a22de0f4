#include "bytewrist/daemon/startup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "bytewrist/robstride/faults.hpp"
#include "loop/fake_motors.hpp"
#include "loop/loop_rig.hpp"

namespace bytewrist::daemon {
namespace {

// The fake drives answer on their own thread while start-up waits for them.
struct StartupRig {
  StartupRig()
      : config(loop::testing::rig_config()),
        pair(can::SocketPair::create().value()),
        controller(*control::Controller::create(config::controller_settings(config))),
        motors(pair.peer, config) {
    config.timeouts.startup = 0.2;
  }
  ~StartupRig() { stop(); }

  void start() {
    thread = std::thread([this] {
      while (!done) {
        for (const CanFrame& f : motors.answer_all()) sent.push_back(f);
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    });
  }
  void stop() {
    done = true;
    if (thread.joinable()) thread.join();
  }

  config::Config config;
  can::SocketPair pair;
  control::Controller controller;
  loop::testing::FakeMotors motors;
  std::vector<CanFrame> sent;  // read only after stop()
  std::atomic<bool> done{false};
  std::thread thread;
};

TEST(StartUp, FindsEveryMotorAndMeasuresThePose) {
  StartupRig rig;
  rig.motors.position = {0.2, 0.0, 0.0};
  rig.start();
  const auto report = start_up_motors(rig.pair.bus, rig.config, rig.controller);
  rig.stop();
  ASSERT_TRUE(report) << report.error().message();
  EXPECT_NEAR(report->motors[0].position, 0.2, 1e-3);
  EXPECT_NEAR(report->rpy[2], 0.2, 1e-3);  // motor 1 alone turns every linkage: a yaw
  EXPECT_TRUE(rig.controller.measured().has_value());
}

TEST(StartUp, WritesOperationControlAndTheCanTimeoutToEveryMotorWhileStopped) {
  StartupRig rig;
  rig.config.timeouts.motor_can_timeout = 0.1;
  rig.start();
  ASSERT_TRUE(start_up_motors(rig.pair.bus, rig.config, rig.controller));
  rig.stop();
  for (int motor = 1; motor <= 3; ++motor) {
    bool stopped = false, run_mode = false, can_timeout = false;
    for (const CanFrame& f : rig.sent) {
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
  rig.motors.silent[2] = true;
  rig.start();
  const auto report = start_up_motors(rig.pair.bus, rig.config, rig.controller);
  rig.stop();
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
  const auto report = start_up_motors(rig.pair.bus, rig.config, rig.controller);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, StartupErrc::kSendFailed);
  EXPECT_EQ(report.error().send_error, can::SendError::interface_down);
  EXPECT_EQ(report.error().message().find("did not answer"), std::string::npos)
      << report.error().message();
}

TEST(StartUp, RefusesAMotorReportingFaults) {
  StartupRig rig;
  rig.motors.faults[1] = robstride::status_fault::under_voltage;
  rig.start();
  const auto report = start_up_motors(rig.pair.bus, rig.config, rig.controller);
  rig.stop();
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
  rig.motors.position = {motor[0], motor[1], motor[2]};
  rig.start();
  const auto report = start_up_motors(rig.pair.bus, rig.config, rig.controller);
  rig.stop();
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, StartupErrc::kImplausiblePose);
  EXPECT_EQ(report.error().plausibility.code, control::PlausibilityErrc::kOutsideWorkspace);
  EXPECT_NE(report.error().message().find("implausible measured pose"), std::string::npos)
      << report.error().message();
}

}  // namespace
}  // namespace bytewrist::daemon
