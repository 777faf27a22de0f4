// The control.velocity_feedforward switch: on (the default) the motors get the shaped pose's rate
// as their velocity target; off they get zero and the same positions.
#include <gtest/gtest.h>

#include "bytewrist/config_loader.hpp"
#include "bytewrist/controller.hpp"

namespace bytewrist {
namespace {

constexpr double kDt = 0.002;

Controller started(bool feedforward) {
  Config config;
  for (int i = 0; i < 3; ++i) config.motors[i].id = i + 1;
  config.control.velocity_feedforward = feedforward;
  auto controller = *Controller::create(config);
  const auto kinematics = Kinematics::create(Geometry{}, 0.05);
  EXPECT_TRUE(controller.measure(ActuationMap::nested().motor_from_theta(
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

TEST(VelocityFeedforward, IsOnByDefault) {
  EXPECT_TRUE(Config{}.control.velocity_feedforward);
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

TEST(VelocityFeedforward, IsReadFromTheControlSection) {
  const auto config = parse_config(
      "motors:\n  - {id: 1}\n  - {id: 2}\n  - {id: 3}\ncontrol:\n  velocity_feedforward: false\n");
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_FALSE(config->control.velocity_feedforward);
}

TEST(VelocityFeedforward, AnUnknownKeyInTheControlSectionIsRefused) {
  const auto config = parse_config(
      "motors:\n  - {id: 1}\n  - {id: 2}\n  - {id: 3}\ncontrol:\n  feedforward: false\n");
  ASSERT_FALSE(config);
  EXPECT_NE(config.error().what().find("control"), std::string::npos) << config.error().what();
}

}  // namespace
}  // namespace bytewrist
