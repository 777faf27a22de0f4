// The loop's path from a command the controller's last guard refuses to the safe state: with motor
// 1's zero offset just below the end of its model's range (+12.57 rad), a turn of yaw drives it
// there, and the cycle that would command it beyond latches command_guard for that motor, sends no
// stiff frame from then on, and stops every motor.
#include <gtest/gtest.h>

#include <vector>

#include "loop/loop_rig.hpp"

namespace bytewrist::loop {
namespace {

using testing::decode_request_of;
using testing::LoopRig;

constexpr double kRangeEnd = 12.57;  // the RS05's encodable position

config::Config near_the_range_end() {
  config::Config config = testing::rig_config();
  config.motors[0].zero_offset = 12.45;  // home: 0.12 rad from the end
  return config;
}

// The frames of one cycle to `motor` that command stiffness (an operation frame with Kp > 0).
int stiff_frames(const std::vector<CanFrame>& frames) {
  int n = 0;
  for (const CanFrame& f : frames) {
    const auto m = decode_request_of(f, robstride::split_id(f.id).dest);
    const auto* control = m ? std::get_if<robstride::OperationControl>(&*m) : nullptr;
    n += control != nullptr && control->command.kp > 0.0;
  }
  return n;
}

TEST(CommandGuardLoop, AMotorDrivenToItsRangeEndLatchesCommandGuardAndStopsEveryMotor) {
  LoopRig rig(near_the_range_end(), {12.45, 0.0, 0.0});
  ASSERT_EQ(rig.request(control::Request::enable).verdict, control::Verdict::accepted);
  rig.run(LoopRig::kEnableCycles);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  rig.channels.setpoints.write({0.0, 0.0, 0.3}, rig.now);  // yaw turns motor 1 alone

  int cycle = 0;
  std::vector<CanFrame> sent;
  for (; cycle < 1000 && rig.snapshot().state == control::DaemonState::enabled; ++cycle) {
    sent = rig.step();
    ASSERT_LE(rig.snapshot().motors[0].cmd_position, kRangeEnd) << "cycle " << cycle;
  }
  const StatusRecord s = rig.snapshot();
  ASSERT_EQ(s.state, control::DaemonState::fault) << "never refused, after " << cycle << " cycles";
  EXPECT_EQ(s.fault.kind, control::FaultKind::command_guard);
  EXPECT_EQ(s.fault.motor, 0);
  EXPECT_GT(s.motors[0].cmd_position, kRangeEnd - 0.01);  // it got to the end, not short of it
  EXPECT_EQ(stiff_frames(sent), 0) << "the refusing cycle sent a stiff frame";

  for (int i = 0; i < 200; ++i) EXPECT_EQ(stiff_frames(rig.step()), 0) << "after the fault";
  int stops = 0;
  for (const CanFrame& f : rig.step()) {
    stops += robstride::split_id(f.id).type == static_cast<int>(robstride::CommType::stop);
  }
  EXPECT_EQ(stops, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(rig.motors.motor(i).mode(), robstride::MotorMode::reset) << "motor " << i + 1;
  }
}

}  // namespace
}  // namespace bytewrist::loop
