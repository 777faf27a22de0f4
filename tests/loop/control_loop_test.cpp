#include "bytewrist/loop/control_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <variant>
#include <vector>

#include "loop/loop_rig.hpp"

namespace bytewrist::loop {
namespace {

using testing::decode_request_of;
using testing::LoopRig;

int count_type(const std::vector<CanFrame>& frames, robstride::CommType type) {
  int n = 0;
  for (const CanFrame& f : frames) n += robstride::split_id(f.id).type == static_cast<int>(type);
  return n;
}

TEST(ControlLoop, PollsEveryMotorWithAStopWhileReady) {
  LoopRig rig;
  const auto sent = rig.step();
  EXPECT_EQ(count_type(sent, robstride::CommType::stop), 3);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::ready);
}

TEST(ControlLoop, EnablesAndThenCommandsTheMeasuredPose) {
  LoopRig rig({0.3, -0.2, 0.25});
  const RequestResult result = rig.request(control::Request::enable);
  EXPECT_EQ(result.verdict, control::Verdict::accepted);
  rig.run(LoopRig::kEnableCycles);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  const auto sent = rig.step();
  ASSERT_EQ(count_type(sent, robstride::CommType::operation_control), 3);
  const std::array<double, 3> measured{0.3, -0.2, 0.25};
  for (const CanFrame& f : sent) {
    const int motor = robstride::split_id(f.id).dest;
    const auto m = decode_request_of(f, motor);
    ASSERT_TRUE(m);
    const auto& control = std::get<robstride::OperationControl>(*m);
    EXPECT_NEAR(control.command.position, measured[motor - 1], 1e-3) << "motor " << motor;
  }
}

TEST(ControlLoop, CommandsRunTimeGainsFromTheNextCycleOnAndShowsThem) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  const std::uint64_t change = rig.channels.gains.write(1, 32.0, 0.7);
  const auto sent = rig.step();
  const StatusRecord s = rig.snapshot();
  EXPECT_EQ(s.gains_applied, change);
  EXPECT_EQ(s.motors[1].kp, 32.0);
  EXPECT_EQ(s.motors[1].kd, 0.7);
  EXPECT_EQ(s.motors[0].kp, 20.0);
  ASSERT_EQ(count_type(sent, robstride::CommType::operation_control), 3);
  for (const CanFrame& f : sent) {
    const int motor = robstride::split_id(f.id).dest;
    const auto m = decode_request_of(f, motor);
    ASSERT_TRUE(m);
    const auto& control = std::get<robstride::OperationControl>(*m);
    // The frame's 16-bit fields: 500/65535 and 5/65535 a step.
    EXPECT_NEAR(control.command.kp, motor == 2 ? 32.0 : 20.0, 0.01) << "motor " << motor;
    EXPECT_NEAR(control.command.kd, motor == 2 ? 0.7 : 0.4, 1e-4) << "motor " << motor;
  }
}

TEST(ControlLoop, IgnoresASetpointSentBeforeTheEnable) {
  LoopRig rig;
  rig.channels.setpoints.write({0.3, 0.0, 0.0}, rig.now);
  rig.request(control::Request::enable);
  rig.run(200);
  // It holds the measured pose (0: the request is taken in the first cycle, before any reply),
  // never the 0.3 sent before the enable.
  EXPECT_NEAR(rig.snapshot().rpy_cmd[0], 0.0, 1e-3);
}

TEST(ControlLoop, TracksASetpointSentAfterTheEnable) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.channels.setpoints.write({0.3, -0.1, 0.5}, rig.now);
  rig.run(500);
  const StatusRecord s = rig.snapshot();
  EXPECT_NEAR(s.rpy_cmd[0], 0.3, 1e-6);
  EXPECT_NEAR(s.rpy_meas[0], 0.3, 1e-3);
  EXPECT_NEAR(s.rpy_meas[2], 0.5, 1e-3);
}

TEST(ControlLoop, ReportsAStaleSetpointAndHoldsItsPoseWithoutAFault) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.channels.setpoints.write({0.2, 0.0, 0.0}, rig.now);
  rig.run(400);  // 0.8 s > setpoint_stale 0.5 s
  const StatusRecord s = rig.snapshot();
  EXPECT_TRUE(s.setpoint_stale);
  EXPECT_EQ(s.state, control::DaemonState::enabled);
  EXPECT_NEAR(s.rpy_cmd[0], 0.2, 1e-9);
}

TEST(ControlLoop, BringsTheCommandToRestShortOfASetpointWhoseTtlRanOutUntilANewerOne) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.channels.setpoints.write({0.0, 0.5, 0.0}, rig.now, std::chrono::milliseconds(20));
  rig.run(200);  // 0.4 s: from rest, ~22 ms at 60 rad/s^2 and the braking cover ~30 mrad
  StatusRecord s = rig.snapshot();
  EXPECT_TRUE(s.setpoint_expired);
  EXPECT_EQ(s.state, control::DaemonState::enabled);
  EXPECT_GT(s.rpy_cmd[1], 0.0);
  EXPECT_LT(s.rpy_cmd[1], 0.05);
  EXPECT_NEAR(s.rpy_cmd[1], s.rpy_goal[1], 1e-9);  // at rest where it braked to
  const std::array<double, 3> rest = s.rpy_cmd;
  rig.run(100);
  EXPECT_EQ(rig.snapshot().rpy_cmd, rest);
  rig.channels.setpoints.write({0.0, 0.5, 0.0}, rig.now);  // the same, without a ttl
  rig.run(200);
  s = rig.snapshot();
  EXPECT_FALSE(s.setpoint_expired);
  EXPECT_NEAR(s.rpy_cmd[1], 0.5, 1e-9);
}

TEST(ControlLoop, LatchesMotorSilentAndStopsEveryMotor) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.inject("silent 2");
  rig.run(30);  // 60 ms > feedback timeout 20 ms
  const StatusRecord s = rig.snapshot();
  ASSERT_EQ(s.state, control::DaemonState::fault);
  EXPECT_EQ(s.fault.kind, control::FaultKind::motor_silent);
  EXPECT_EQ(s.fault.motor, 1);
  rig.run(60);  // past the damping time
  auto sent = rig.step();
  // A probe's cycle reads canTimeout back instead (every tenth): the next is stop frames.
  if (count_type(sent, robstride::CommType::read_param) > 0) sent = rig.step();
  EXPECT_EQ(count_type(sent, robstride::CommType::operation_control), 0);
  EXPECT_GE(count_type(sent, robstride::CommType::stop), 2);  // the silent one waits for its reply
  EXPECT_EQ(rig.motors.motor(0).mode(), robstride::MotorMode::reset);
  EXPECT_EQ(rig.motors.motor(2).mode(), robstride::MotorMode::reset);
}

TEST(ControlLoop, DampsBeforeStoppingAfterAFault) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.inject("fault 3 over_temperature");
  rig.step();
  const auto sent = rig.step();
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::fault);
  for (const CanFrame& f : sent) {
    const auto m = decode_request_of(f, robstride::split_id(f.id).dest);
    ASSERT_TRUE(m);
    const auto* control = std::get_if<robstride::OperationControl>(&*m);
    ASSERT_NE(control, nullptr) << "expected a damping frame first";
    EXPECT_DOUBLE_EQ(control->command.kp, 0.0);
    EXPECT_NEAR(control->command.kd, 0.4, 1e-3);
  }
}

TEST(ControlLoop, LatchesLeftRunModeWhenAMotorDropsToReset) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.inject("reset 1");
  rig.run(3);
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::left_run_mode);
  EXPECT_EQ(rig.snapshot().fault.motor, 0);
}

TEST(ControlLoop, RefusesEnableWhileAFaultIsLatched) {
  LoopRig rig;
  rig.inject("silent 1");
  rig.run(30);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::fault);
  EXPECT_EQ(rig.request(control::Request::enable).verdict, control::Verdict::refused);
}

TEST(ControlLoop, RefusesClearFaultWhileTheCauseRemains) {
  LoopRig rig;
  rig.inject("silent 1");
  rig.run(30);
  const RequestResult result = rig.request(control::Request::clear_fault);
  EXPECT_EQ(result.verdict, control::Verdict::refused);
  EXPECT_TRUE(result.has_cause);
  EXPECT_EQ(result.cause.kind, control::FaultKind::motor_silent);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::fault);
}

TEST(ControlLoop, ClearsAFaultOnceTheCauseIsGoneAndEnablesAgain) {
  LoopRig rig;
  rig.inject("fault 2 over_current");
  rig.run(3);
  ASSERT_EQ(rig.snapshot().state, control::DaemonState::fault);
  // The clear_fault stop frames (type 4, byte 0 = 1) clear the drive's own latch.
  EXPECT_EQ(rig.request(control::Request::clear_fault).verdict, control::Verdict::accepted);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::ready);
  EXPECT_EQ(rig.request(control::Request::enable).verdict, control::Verdict::accepted);
  rig.run(LoopRig::kEnableCycles);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::enabled);
}

TEST(ControlLoop, SendsEveryMotorAFrameEveryCycleWhileItsRepliesComeLate) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  // Motor 1's replies come three cycles (6 ms) late: each still answers a frame, so the motor
  // keeps getting one every cycle and nothing is missing once they flow.
  rig.inject("late 1 6ms");
  rig.run(10);
  const std::uint64_t misses = rig.snapshot().motors[0].reply_misses;
  for (int i = 0; i < 200; ++i) {
    const std::vector<CanFrame> sent = rig.step();
    ASSERT_EQ(sent.size(), 3u) << "cycle " << i;
  }
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::enabled);
  EXPECT_EQ(rig.snapshot().motors[0].reply_misses, misses);
}

TEST(ControlLoop, LatchesRepliesMissingWhenAMotorDropsMostOfItsReplies) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.inject("drop 1 0.7");
  for (int i = 0; i < 500 && rig.snapshot().state != control::DaemonState::fault; ++i) rig.step();
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::replies_missing);
  EXPECT_EQ(rig.snapshot().fault.motor, 0);
}

TEST(ControlLoop, LatchesInterfaceLostWhenTheBusGoesAway) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.pair.peer.disconnect();
  for (int i = 0; i < 3; ++i) rig.loop->cycle(rig.now += LoopRig::kPeriod);
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::interface_lost);
}

TEST(ControlLoop, ShutdownRampsToHoldStopsEveryMotorAndFinishesCleanly) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.channels.setpoints.write({0.0, 0.0, 3.0}, rig.now);
  rig.run(100);  // moving at the rate limit
  rig.channels.shutdown = true;
  for (int i = 0; i < 1000 && !rig.loop->finished(); ++i) rig.step();
  EXPECT_TRUE(rig.loop->finished());
  EXPECT_TRUE(rig.loop->stopped_cleanly());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(rig.motors.motor(i).mode(), robstride::MotorMode::reset);
}

// A disable while moving, frame by frame: operation frames that bring the commanded yaw to rest
// within the acceleration limit, then damping (no stiffness, at rest), then stop frames.
TEST(ControlLoop, DisableWhileMovingDeceleratesThenDampsThenStops) {
  constexpr double kVelocityLsb = 100.0 / 65535.0;  // RS05's ±50 rad/s in 16 bits
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.channels.setpoints.write({0.0, 0.0, 3.0}, rig.now);
  rig.run(100);  // yawing at the rate limit
  const std::uint64_t sequence = rig.channels.requests.post(control::Request::disable);
  enum class Phase { ramp, damp, stop } phase = Phase::ramp;
  std::vector<double> ramp_velocities;  // motor 1's commanded velocity: the yaw rate
  int damp_cycles = 0, stop_cycles = 0;
  for (int i = 0; i < 2000 && stop_cycles < 3; ++i) {
    const auto sent = rig.step();
    ASSERT_EQ(sent.size(), 3u);
    const auto m = decode_request_of(sent[0], 1);
    ASSERT_TRUE(m);
    if (const auto* op = std::get_if<robstride::OperationControl>(&*m)) {
      if (op->command.kp > 0.0) {
        ASSERT_EQ(phase, Phase::ramp) << "stiff command after the ramp, cycle " << i;
        ramp_velocities.push_back(op->command.velocity);
      } else {
        ASSERT_NE(phase, Phase::stop) << "damping after the stop, cycle " << i;
        EXPECT_NEAR(op->command.velocity, 0.0, kVelocityLsb);
        phase = Phase::damp;
        ++damp_cycles;
      }
    } else {
      ASSERT_TRUE(std::holds_alternative<robstride::Stop>(*m)) << "cycle " << i;
      phase = Phase::stop;
      ++stop_cycles;
    }
  }
  ASSERT_TRUE(rig.channels.requests.answer_to(sequence));
  EXPECT_EQ(rig.channels.requests.answer_to(sequence)->verdict, control::Verdict::accepted);
  EXPECT_EQ(rig.snapshot().state, control::DaemonState::ready);
  // Decelerating from the rate limit: at most the acceleration limit's change a cycle (in yaw,
  // motor 1 turns with the yaw one to one), and down to rest.
  ASSERT_GT(ramp_velocities.size(), 10u);
  EXPECT_GT(std::abs(ramp_velocities.front()), 5.0);
  EXPECT_NEAR(ramp_velocities.back(), 0.0, kVelocityLsb);
  const double per_cycle = rig.config.limits.max_acceleration * 0.002;
  for (std::size_t k = 1; k < ramp_velocities.size(); ++k) {
    EXPECT_LE(std::abs(ramp_velocities[k] - ramp_velocities[k - 1]), per_cycle + 2 * kVelocityLsb)
        << k;
  }
  // Damping for timeouts.disable_damping (0.5 s: 250 cycles), then the stop.
  EXPECT_NEAR(damp_cycles, 250, 2);
}

TEST(ControlLoop, TellsItsOwnStallFromASilentMotor) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  // The loop is not run for 60 ms (a stall of the process or the host) and wakes before the
  // drives' replies to its last frames are on the wire: that gap is the loop's, not the motors'.
  rig.now += std::chrono::milliseconds(60);
  rig.loop->cycle(rig.now);
  rig.take_sent();
  rig.run(20);
  const auto s = rig.snapshot();
  EXPECT_EQ(s.state, control::DaemonState::enabled);
  EXPECT_EQ(s.loop.stalls, 1u);
  EXPECT_GE(s.loop.longest_stall_ms, 60.0);
}

TEST(ControlLoop, StillFindsASilentMotorThatStaysSilentAfterAStall) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.inject("silent 2");
  rig.now += std::chrono::milliseconds(60);
  rig.loop->cycle(rig.now);
  rig.take_sent();
  int cycles = 0;
  while (rig.snapshot().state != control::DaemonState::fault && cycles < 100) {
    rig.step();
    ++cycles;
  }
  EXPECT_EQ(rig.snapshot().fault.kind, control::FaultKind::motor_silent);
  EXPECT_EQ(rig.snapshot().fault.motor, 1);
  // Within the feedback timeout (20 ms = 10 cycles) of the loop running again, and not before.
  EXPECT_GE(cycles, 9);
  EXPECT_LE(cycles, 12);
}

TEST(ControlLoop, NamesAStallLongerThanTheMotorsCanTimeoutLoopStalled) {
  LoopRig rig;
  rig.request(control::Request::enable);
  rig.run(LoopRig::kEnableCycles);
  rig.now += std::chrono::milliseconds(150);  // canTimeout 0.1 s: the drives have stopped
  rig.loop->cycle(rig.now);
  const auto s = rig.snapshot();
  EXPECT_EQ(s.state, control::DaemonState::fault);
  EXPECT_EQ(s.fault.kind, control::FaultKind::loop_stalled);
}

}  // namespace
}  // namespace bytewrist::loop
