#include "bytewrist/emu/motor_physics.hpp"

#include <gtest/gtest.h>

namespace bytewrist::emu {
namespace {

constexpr long kOneSecond = 10000;  // steps of 100 µs

TorqueCommand hold(double position, double kp, double kd, double limit = 5.5) {
  TorqueCommand command;
  command.position = position;
  command.kp = kp;
  command.kd = kd;
  command.limit = limit;
  return command;
}

TEST(MotorPhysics, SettlesOnThePositionSetpointUnderPdControl) {
  MotorPhysics motor{PhysicsParams{}};
  motor.advance(kOneSecond, hold(0.5, 20, 0.4));
  EXPECT_NEAR(motor.state().position, 0.5, 0.002);  // within Coulomb friction / Kp
  EXPECT_NEAR(motor.state().velocity, 0.0, 1e-3);
}

TEST(MotorPhysics, SaturatesTheTorqueAtTheLimit) {
  MotorPhysics motor{PhysicsParams{}};
  motor.advance(1, hold(10.0, 500, 0, 5.5));
  EXPECT_DOUBLE_EQ(motor.state().torque, 5.5);
}

TEST(MotorPhysics, AppliesNoTorqueWithoutALimit) {
  MotorPhysics motor{PhysicsParams{}};
  motor.advance(100, hold(1.0, 50, 1, 0));
  EXPECT_EQ(motor.state().torque, 0.0);
  EXPECT_EQ(motor.state().position, 0.0);
}

TEST(MotorPhysics, StaysAtRestBelowTheBreakawayTorque) {
  PhysicsParams params;
  params.coulomb = 0.1;
  MotorPhysics motor{params};
  TorqueCommand push;
  push.torque = 0.05;
  push.limit = 5.5;
  motor.advance(kOneSecond, push);
  EXPECT_EQ(motor.state().position, 0.0);
}

TEST(MotorPhysics, CoastsToAStopUnderFriction) {
  MotorPhysics motor{PhysicsParams{}};
  TorqueCommand spin;
  spin.torque = 1.0;
  spin.limit = 5.5;
  motor.advance(1000, spin);
  ASSERT_GT(motor.state().velocity, 1.0);
  motor.advance(5 * kOneSecond, TorqueCommand{});
  EXPECT_EQ(motor.state().velocity, 0.0);
}

TEST(MotorPhysics, HeatsUpUnderTorqueAndCoolsTowardAmbient) {
  PhysicsParams params;
  params.coulomb = 10.0;  // a stalled shaft: the full torque goes into heat
  MotorPhysics motor{params};
  motor.advance(10 * kOneSecond, hold(10.0, 500, 0, 5.0));
  const double hot = motor.state().temperature;
  EXPECT_GT(hot, params.ambient + 5.0);
  motor.advance(60 * kOneSecond, TorqueCommand{});
  EXPECT_LT(motor.state().temperature, hot);
  EXPECT_GT(motor.state().temperature, params.ambient);
}

}  // namespace
}  // namespace bytewrist::emu
