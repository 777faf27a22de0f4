// The control.velocity_feedforward switch: on (the default) the motors get the shaped pose's rate
// as their velocity target; off they get zero and the same positions.
#include <gtest/gtest.h>

#include "bytewrist/control/controller.hpp"

namespace bytewrist::control {
namespace {

constexpr double kDt = 0.002;

Controller started(bool feedforward) {
  ControllerSettings settings;
  settings.velocity_feedforward = feedforward;
  auto controller = *Controller::create(settings);
  const auto kinematics = kinematics::Kinematics::create(kinematics::Geometry{}, 0.05);
  EXPECT_TRUE(controller.measure(kinematics::ActuationMap::nested().motor_from_theta(
      kinematics->inverse(Eigen::Vector3d::Zero())->theta)));
  EXPECT_TRUE(controller.start_from_measured());
  return controller;
}

// 100 cycles towards a yaw of 3 rad: the shaped pose is moving at full speed by then.
CycleCommand moving(Controller& controller) {
  Expected<CycleCommand, CycleError> command = controller.step(Eigen::Vector3d(0, 0, 3.0), kDt);
  for (int i = 0; i < 100; ++i) command = controller.step(Eigen::Vector3d(0, 0, 3.0), kDt);
  EXPECT_TRUE(command);
  return *command;
}

TEST(VelocityFeedforward, OffSendsZeroVelocityAtTheSamePositions) {
  auto with = started(true);
  auto without = started(false);
  const CycleCommand on = moving(with);
  const CycleCommand off = moving(without);
  EXPECT_GT(on.motors[0].velocity, 1.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(off.motors[i].velocity, 0.0);
    EXPECT_DOUBLE_EQ(off.motors[i].position, on.motors[i].position);
  }
}

}  // namespace
}  // namespace bytewrist::control
