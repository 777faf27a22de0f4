// The control section of the configuration and the control core's settings built from it.
#include <gtest/gtest.h>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"

namespace bytewrist::config {
namespace {

TEST(VelocityFeedforward, IsOnByDefault) {
  EXPECT_TRUE(Config{}.control.velocity_feedforward);
  EXPECT_TRUE(control::ControllerSettings{}.velocity_feedforward);
}

TEST(VelocityFeedforward, IsReadFromTheControlSection) {
  const auto config = parse_config(
      "motors:\n  - {id: 1, kp: 20, kd: 0.4}\n  - {id: 2, kp: 20, kd: 0.4}\n  - {id: 3, kp: 20, "
      "kd: 0.4}\n"
      "control:\n  velocity_feedforward: false\n");
  ASSERT_TRUE(config) << config.error().what();
  EXPECT_FALSE(config->control.velocity_feedforward);
}

TEST(VelocityFeedforward, AnUnknownKeyInTheControlSectionIsRefused) {
  const auto config = parse_config(
      "motors:\n  - {id: 1, kp: 20, kd: 0.4}\n  - {id: 2, kp: 20, kd: 0.4}\n  - {id: 3, kp: 20, "
      "kd: 0.4}\n"
      "control:\n  feedforward: false\n");
  ASSERT_FALSE(config);
  EXPECT_NE(config.error().what().find("control"), std::string::npos) << config.error().what();
}

TEST(ControllerSettings, CarryEveryValueTheControlCoreUses) {
  Config config;
  config.geometry_tolerance = 0.01;
  config.actuation[2][1] = -2.0;
  config.workspace = {0.6, 0.03};
  config.limits = {2.5, 30.0};
  config.control.velocity_feedforward = false;
  for (int i = 0; i < 3; ++i) {
    config.motors[i].direction = i == 1 ? -1 : 1;
    config.motors[i].zero_offset = 0.1 * i;
    config.motors[i].model = i == 2 ? "RS03" : "RS05";
    config.motors[i].kp = 20.0 + i;
    config.motors[i].kd = 0.5 + i;
  }
  const control::ControllerSettings settings = controller_settings(config);
  EXPECT_EQ(settings.geometry_tolerance, 0.01);
  EXPECT_EQ(settings.actuation, config.actuation);
  EXPECT_EQ(settings.workspace_radius, 0.6);
  EXPECT_EQ(settings.workspace_margin, 0.03);
  EXPECT_EQ(settings.limits.max_velocity, 2.5);
  EXPECT_EQ(settings.limits.max_acceleration, 30.0);
  EXPECT_FALSE(settings.velocity_feedforward);
  EXPECT_EQ(settings.directions, (std::array<int, 3>{1, -1, 1}));
  EXPECT_EQ(settings.zero_offsets, (std::array<double, 3>{0.0, 0.1, 0.2}));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(settings.motors[i].model, config.motors[i].model);
    EXPECT_EQ(settings.motors[i].kp, config.motors[i].kp);
    EXPECT_EQ(settings.motors[i].kd, config.motors[i].kd);
  }
}

}  // namespace
}  // namespace bytewrist::config
