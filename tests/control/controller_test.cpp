#include "bytewrist/control/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include "bytewrist/control/trajectory.hpp"

namespace bytewrist::control {
namespace {

constexpr double kDt = 0.002;

ControllerSettings make_settings() {
  ControllerSettings settings;
  for (int i = 0; i < 3; ++i) {
    settings.motors[i].kp = 20.0 + i;
    settings.motors[i].kd = 0.4 + 0.1 * i;
  }
  return settings;
}

// The motor positions the nested default mapping gives for a pose.
Eigen::Vector3d motors_at(const Eigen::Vector3d& rpy) {
  const auto kinematics = kinematics::Kinematics::create(kinematics::Geometry{}, 0.05);
  const auto ik = kinematics->inverse(rpy);
  return kinematics::ActuationMap::nested().motor_from_theta(ik->theta);
}

Controller started_at(const Eigen::Vector3d& rpy) {
  auto controller = *Controller::create(make_settings());
  EXPECT_TRUE(controller.measure(motors_at(rpy)));
  EXPECT_TRUE(controller.start_from_measured());
  return controller;
}

TEST(Controller, MeasuresThePoseOfTheMotorPositions) {
  auto controller = *Controller::create(make_settings());
  const auto pose = controller.measure(motors_at(Eigen::Vector3d(0.3, -0.2, 0.4)));
  ASSERT_TRUE(pose);
  EXPECT_LT((pose->fk.rpy - Eigen::Vector3d(0.3, -0.2, 0.4)).norm(), 1e-9);
}

TEST(Controller, FirstCommandAfterStartEqualsTheMeasuredPose) {
  const Eigen::Vector3d measured(0.25, 0.3, -0.6);
  auto controller = started_at(measured);
  // Even with a far target, the first command is the measured pose (the shaper starts at rest).
  const auto command = controller.step(Eigen::Vector3d(-0.5, -0.4, 2.0), kDt);
  ASSERT_TRUE(command);
  const Eigen::Vector3d motors = motors_at(measured);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(command->motors[i].position, motors[i], 40.0 * kDt * kDt) << "motor " << i;
  }
}

TEST(Controller, HoldsTheMeasuredPoseExactlyWhenTheTargetIsThere) {
  const Eigen::Vector3d measured(0.25, 0.3, -0.6);
  auto controller = started_at(measured);
  const auto command = controller.step(measured, kDt);
  ASSERT_TRUE(command);
  const Eigen::Vector3d motors = motors_at(measured);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(command->motors[i].position, motors[i], 1e-9);
}

TEST(Controller, RefusesToStartWithoutAMeasurement) {
  auto controller = *Controller::create(make_settings());
  EXPECT_FALSE(controller.start_from_measured());
}

TEST(Controller, KeepsEveryCommandInsideTheWorkspaceForATargetOutsideIt) {
  auto controller = started_at(Eigen::Vector3d::Zero());
  for (int i = 0; i < 1000; ++i) {
    const auto command = controller.step(Eigen::Vector3d(5.0, -3.0, 0.0), kDt);
    ASSERT_TRUE(command);
    ASSERT_LT(std::hypot(command->rpy[0], command->rpy[1]), 0.7 - 0.02 + 1e-12);
  }
  EXPECT_NEAR(std::hypot(controller.shaped_pose()[0], controller.shaped_pose()[1]), 0.68, 1e-9);
}

TEST(Controller, HoldsThePoseForANonFiniteTarget) {
  auto controller = started_at(Eigen::Vector3d(0.1, 0.1, 0.0));
  const auto command = controller.step(Eigen::Vector3d(std::nan(""), 0.0, 0.0), kDt);
  ASSERT_TRUE(command);
  EXPECT_LT((command->rpy - Eigen::Vector3d(0.1, 0.1, 0.0)).norm(), 1e-12);
}

TEST(Controller, UsesTheConfiguredGainsPerMotor) {
  auto controller = started_at(Eigen::Vector3d::Zero());
  const auto command = controller.step(Eigen::Vector3d::Zero(), kDt);
  ASSERT_TRUE(command);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(command->motors[i].kp, 20.0 + i);
    EXPECT_DOUBLE_EQ(command->motors[i].kd, 0.4 + 0.1 * i);
    EXPECT_DOUBLE_EQ(command->motors[i].torque, 0.0);
  }
}

TEST(Controller, FeedsTheYawRateForwardToMotorOne) {
  auto controller = started_at(Eigen::Vector3d::Zero());
  Expected<CycleCommand, CycleError> command = controller.step(Eigen::Vector3d(0, 0, 3.0), kDt);
  for (int i = 0; i < 200; ++i) command = controller.step(Eigen::Vector3d(0, 0, 3.0), kDt);
  ASSERT_TRUE(command);
  // Pure yaw turns all linkages together: theta_dot = yaw rate, so only stage 1 moves.
  EXPECT_NEAR(command->motors[0].velocity, command->rpy_rate[2], 1e-9);
  EXPECT_GT(command->motors[0].velocity, 1.0);
  EXPECT_NEAR(command->motors[1].velocity, 0.0, 1e-9);
  EXPECT_NEAR(command->motors[2].velocity, 0.0, 1e-9);
}

TEST(Controller, CrossingYawPiDoesNotSpinMotorOne) {
  auto controller = started_at(Eigen::Vector3d(0.0, 0.0, 3.1));
  double previous = controller.step(Eigen::Vector3d(0.0, 0.0, 3.1), kDt)->motors[0].position;
  for (int i = 0; i < 500; ++i) {
    const auto command = controller.step(Eigen::Vector3d(0.0, 0.0, -3.0), kDt);
    ASSERT_TRUE(command);
    ASSERT_LT(std::abs(command->motors[0].position - previous), 0.01) << "step " << i;
    previous = command->motors[0].position;
  }
  EXPECT_NEAR(previous, 2.0 * std::numbers::pi - 3.0, 1e-6);
}

TEST(Controller, RefusesAMeasuredPoseOutsideTheWorkspace) {
  auto controller = *Controller::create(make_settings());
  const auto pose = controller.measure(motors_at(Eigen::Vector3d(0.77, 0.0, 0.0)));
  ASSERT_FALSE(pose);
  EXPECT_EQ(pose.error().code, PlausibilityErrc::kOutsideWorkspace);
}

TEST(Controller, RefusesMotorPositionsThatGiveNoPose) {
  auto controller = *Controller::create(make_settings());
  EXPECT_FALSE(controller.measure(Eigen::Vector3d(0.0, 2.5, -2.5)));
}

TEST(Controller, RefusesNonFiniteMotorPositions) {
  auto controller = *Controller::create(make_settings());
  EXPECT_FALSE(controller.measure(Eigen::Vector3d(std::nan(""), 0.0, 0.0)));
}

TEST(Controller, DampingCommandHasNoStiffnessAndTheConfiguredDamping) {
  auto controller = started_at(Eigen::Vector3d(0.2, 0.0, 0.0));
  ASSERT_TRUE(controller.step(Eigen::Vector3d(0.2, 0.0, 0.0), kDt));  // the damping holds there
  const auto damping = controller.damping_command();
  const Eigen::Vector3d motors = motors_at(Eigen::Vector3d(0.2, 0.0, 0.0));
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(damping[i].kp, 0.0);
    EXPECT_DOUBLE_EQ(damping[i].kd, 0.4 + 0.1 * i);
    EXPECT_DOUBLE_EQ(damping[i].velocity, 0.0);
    EXPECT_NEAR(damping[i].position, motors[i], 1e-9);
  }
}

TEST(Controller, RejectsAnUnknownMotorModel) {
  ControllerSettings settings = make_settings();
  settings.motors[1].model = "RS99";
  const auto controller = Controller::create(settings);
  ASSERT_FALSE(controller);
  EXPECT_EQ(controller.error().code, ControllerSetupErrc::kUnknownModel);
  EXPECT_EQ(controller.error().motor, 1);
  EXPECT_NE(controller.error().message().find("motors[1].model"), std::string::npos);
}

// The largest tilt among the poses the drives can be at while a cycle's frames go out: each motor
// either at its new position or still at the one on the bus.
double largest_mix_tilt(const Eigen::Vector3d& bus, const Eigen::Vector3d& sent) {
  const auto kinematics = kinematics::Kinematics::create(kinematics::Geometry{}, 0.05);
  double largest = 0.0;
  for (int mix = 0; mix < 8; ++mix) {
    Eigen::Vector3d q = bus;
    for (int i = 0; i < 3; ++i) {
      if (mix & (1 << i)) q[i] = sent[i];
    }
    const auto fk = kinematics->forward(kinematics::ActuationMap::nested().theta_from_motor(q));
    largest = std::max(largest, fk ? std::hypot(fk->rpy[0], fk->rpy[1]) : 10.0);
  }
  return largest;
}

Eigen::Vector3d positions_of(const CycleCommand& c) {
  return {c.motors[0].position, c.motors[1].position, c.motors[2].position};
}

// Along the clamp circle, where the mixes grow fastest (at 2.66 rad round it), a step of 0.14 rad
// has a mix beyond 0.75 (one motor moved, two not): with limits that allow it in one cycle, the bus
// guard shortens every step until each mix is inside the limit, and the wrist still gets there.
TEST(Controller, ShortensAStepWhoseMixWithTheBusWouldLeaveTheLimit) {
  ControllerSettings settings = make_settings();
  settings.limits = {1000.0, 1e7};
  auto controller = *Controller::create(settings);
  const double a = 2.66;
  const Eigen::Vector3d from(0.68 * std::cos(a), 0.68 * std::sin(a), 0.0);
  const Eigen::Vector3d to(0.68 * std::cos(a + 0.2), 0.68 * std::sin(a + 0.2), 0.0);
  ASSERT_TRUE(controller.measure(motors_at(from)));
  ASSERT_TRUE(controller.start_from_measured());
  ASSERT_GT(largest_mix_tilt(motors_at(from), motors_at(to)), 0.75);  // unguarded, it would
  Eigen::Vector3d bus = motors_at(from);
  for (int cycle = 0; cycle < 200; ++cycle) {
    const auto command = controller.step(to, kDt);
    ASSERT_TRUE(command) << command.error().message();
    const Eigen::Vector3d sent = positions_of(*command);
    EXPECT_LT(largest_mix_tilt(bus, sent), 0.7) << "cycle " << cycle;
    controller.sent({true, true, true});
    bus = sent;
  }
  EXPECT_GT(controller.steps_shortened(), 0u);
  EXPECT_LT((bus - motors_at(to)).norm(), 1e-6);
}

// A wrist enabled where gravity left it, just past the limit (start-up accepts a measured tilt up
// to kMeasuredTiltTolerance beyond it): the bus is outside already, so no mix can be inside. The
// guard brings it back in, no mix further out than where it was (and a step), instead of holding
// it out there; with frames that do not all go out too (a bus that is a mix must not carry the
// bound outwards).
TEST(Controller, BringsAWristEnabledJustPastTheLimitBackInside) {
  const Eigen::Vector3d from(0.0, 0.707, 0.0);
  const Eigen::Vector3d target(0.2, -0.3, 0.0);
  for (const int skip : {0, 2, 3}) {  // every skip-th cycle one motor's frame does not go out
    auto controller = started_at(from);
    Eigen::Vector3d bus = motors_at(from);
    double largest = 0.0;
    bool came_in = false;  // once the bus is inside the limit, every mix stays inside
    for (int cycle = 0; cycle < 1000; ++cycle) {
      const auto command = controller.step(target, kDt);
      ASSERT_TRUE(command) << command.error().message();
      const Eigen::Vector3d sent = positions_of(*command);
      const double mix = largest_mix_tilt(bus, sent);
      largest = std::max(largest, mix);
      if (came_in) {
        EXPECT_LT(mix, 0.7) << "skip " << skip << ", cycle " << cycle;
      }
      std::array<bool, 3> out{true, true, true};
      if (skip != 0 && cycle % skip == 0) out[cycle % 3] = false;
      controller.sent(out);
      for (int i = 0; i < 3; ++i) {
        if (out[i]) bus[i] = sent[i];
      }
      came_in = came_in || largest_mix_tilt(bus, bus) < 0.7;
    }
    EXPECT_LT(largest, 0.707 + Controller::kRecoveryTiltStep) << "skip " << skip;
    EXPECT_LT((bus - motors_at(target)).norm(), 1e-6) << "skip " << skip << ": held outside";
  }
}

TEST(Controller, LeavesTheStepsOfAShapedMotionAlone) {
  auto controller = started_at(Eigen::Vector3d(0.6, 0.0, 0.0));
  for (int cycle = 0; cycle < 500; ++cycle) {
    const double a = 0.01 * cycle;
    const auto command =
        controller.step(Eigen::Vector3d(0.68 * std::cos(a), 0.68 * std::sin(a), 0), kDt);
    ASSERT_TRUE(command);
    controller.sent({true, true, true});
  }
  EXPECT_EQ(controller.steps_shortened(), 0u);
}

// A motor whose frame did not go out keeps its older position: the next step is checked against
// that one.
TEST(Controller, ChecksTheNextStepAgainstAMotorThatKeptItsOlderPosition) {
  ControllerSettings settings = make_settings();
  settings.limits = {1000.0, 1e7};
  auto controller = *Controller::create(settings);
  const Eigen::Vector3d from(0.68, 0.0, 0.0);
  ASSERT_TRUE(controller.measure(motors_at(from)));
  ASSERT_TRUE(controller.start_from_measured());
  Eigen::Vector3d bus = motors_at(from);
  for (int cycle = 0; cycle < 100; ++cycle) {
    const double a = 0.003 * cycle;
    const auto command =
        controller.step(Eigen::Vector3d(0.68 * std::cos(a), 0.68 * std::sin(a), 0), kDt);
    ASSERT_TRUE(command);
    const Eigen::Vector3d sent = positions_of(*command);
    EXPECT_LT(largest_mix_tilt(bus, sent), 0.7) << "cycle " << cycle;
    // Motor 2's frame goes out every third cycle only.
    const bool second = cycle % 3 == 0;
    controller.sent({true, second, true});
    bus = Eigen::Vector3d(sent[0], second ? sent[1] : bus[1], sent[2]);
  }
}

// A spline through sparse points on the clamp circle bows outside it between them: every command
// the controller makes of its samples is still inside the clamp circle.
TEST(Controller, KeepsEveryCommandOfABulgingTrajectoryInsideTheLimit) {
  std::vector<TimedPose> points;
  for (int k = 0; k <= 6; ++k) {
    const double a = k * std::numbers::pi / 3;
    points.push_back({0.5 * k, {0.68 * std::cos(a), 0.68 * std::sin(a), 0.0}});
  }
  auto plan = std::make_unique<Trajectory>();
  ASSERT_TRUE(plan->build(points, 0.0, *kinematics::Workspace::create(0.7, 0.02), 0));
  double bulge = 0.0;
  auto controller = started_at(Eigen::Vector3d(0.68, 0.0, 0.0));
  for (double t = 0.0; t <= 3.0; t += kDt) {
    const auto sample = plan->sample(from_seconds(t));
    ASSERT_TRUE(sample);
    bulge = std::max(bulge, std::hypot(sample->rpy[0], sample->rpy[1]));
    const auto command = controller.step(sample->rpy, sample->rate, kDt);
    ASSERT_TRUE(command) << command.error().message();
    EXPECT_LE(std::hypot(command->rpy[0], command->rpy[1]), 0.68 + 1e-9) << "t " << t;
    controller.sent({true, true, true});
  }
  EXPECT_GT(bulge, 0.69);  // the spline does leave the disk between its points
}

// At the yaw limit a mix's yaw may be a hair beyond it: the bus guard checks the tilt, so the
// wrist still tilts there.
TEST(Controller, StillTiltsAtTheYawLimit) {
  ControllerSettings settings = make_settings();
  settings.yaw_limit = 1.0;
  auto controller = *Controller::create(settings);
  ASSERT_TRUE(controller.measure(motors_at(Eigen::Vector3d(0.0, 0.0, 1.0))));
  ASSERT_TRUE(controller.start_from_measured());
  for (int cycle = 0; cycle < 500; ++cycle) {
    const auto command = controller.step(Eigen::Vector3d(0.3, -0.4, 1.0), kDt);
    ASSERT_TRUE(command);
    controller.sent({true, true, true});
  }
  EXPECT_LT((controller.shaped_pose() - Eigen::Vector3d(0.3, -0.4, 1.0)).norm(), 1e-9);
  EXPECT_EQ(controller.steps_shortened(), 0u);
}

// The last guard, each refusal provoked through step() with settings that make it fire (where the
// shaping cannot keep it from firing) and on the guard itself with a crafted command. A refused
// step is no command: last_command() stays the one before, so the damping holds where it was.

// A controller at `rpy` for these settings (their own actuation map: zero offsets included).
Controller started_with(const ControllerSettings& settings, const Eigen::Vector3d& rpy) {
  const auto kinematics = kinematics::Kinematics::create(settings.geometry, 0.05);
  const Eigen::Vector3d motors =
      actuation_of(settings)->motor_from_theta(kinematics->inverse(rpy)->theta);
  auto controller = *Controller::create(settings);
  EXPECT_TRUE(controller.measure(motors));
  EXPECT_TRUE(controller.start_from_measured());
  return controller;
}

// Steps towards `target` until a step is refused (returned) or `cycles` pass (nullopt); every
// command before it is checked to be a proper one.
std::optional<CycleError> first_refusal(Controller& controller, const Eigen::Vector3d& target,
                                        int cycles = 2000) {
  for (int i = 0; i < cycles; ++i) {
    const auto command = controller.step(target, kDt);
    if (!command) return command.error();
    EXPECT_TRUE(controller.guard(*command)) << "step " << i;
    controller.sent({true, true, true});
  }
  return std::nullopt;
}

TEST(ControllerGuard, RefusesANonFiniteGainNamingItsMotor) {
  ControllerSettings settings = make_settings();
  settings.motors[1].kd = std::numeric_limits<double>::infinity();
  auto controller = started_with(settings, Eigen::Vector3d(0.1, 0.0, 0.0));
  const auto command = controller.step(Eigen::Vector3d(0.1, 0.0, 0.0), kDt);
  ASSERT_FALSE(command);
  EXPECT_EQ(command.error().code, CycleErrc::kNonFinite);
  EXPECT_EQ(command.error().motor, 1);
  EXPECT_EQ(command.error().message(), "guard: a command is not finite (motor 2)");
  EXPECT_FALSE(controller.last_command());
}

TEST(ControllerGuard, RefusesAMotorDrivenBeyondItsModelsRange) {
  // Motor 1's zero offset 0.12 rad below the RS05's +12.57 rad: a turn of yaw 0.3 (all of it on
  // motor 1) takes it past the end, and the guard refuses the first step that would.
  ControllerSettings settings = make_settings();
  settings.zero_offsets = {12.45, 0.0, 0.0};
  auto controller = started_with(settings, Eigen::Vector3d::Zero());
  const auto refusal = first_refusal(controller, Eigen::Vector3d(0.0, 0.0, 0.3));
  ASSERT_TRUE(refusal) << "a command beyond the range was sent";
  EXPECT_EQ(refusal->code, CycleErrc::kMotorOutOfRange);
  EXPECT_EQ(refusal->motor, 0);
  ASSERT_TRUE(controller.last_command());
  const double last = controller.last_command()->motors[0].position;
  EXPECT_LE(last, 12.57);
  EXPECT_GT(last, 12.57 - 3.0 * kDt);  // refused at the end, not before: one step's worth
  EXPECT_DOUBLE_EQ(controller.damping_command()[0].position, last);
}

TEST(ControllerGuard, RefusesAShapedPoseWithoutAnIkSolution) {
  // A workspace radius beyond what the linkages reach (the shipped 0.7 is well inside it).
  ControllerSettings settings = make_settings();
  settings.workspace_radius = 1.0;
  auto controller = started_with(settings, Eigen::Vector3d::Zero());
  const auto refusal = first_refusal(controller, Eigen::Vector3d(1.0, 0.0, 0.0));
  ASSERT_TRUE(refusal) << "the shaper reached an unreachable pose";
  EXPECT_EQ(refusal->code, CycleErrc::kIkFailed);
  EXPECT_EQ(refusal->kinematics.code, kinematics::KinematicsErrc::kUnreachable);
  ASSERT_TRUE(controller.last_command());
  EXPECT_GT(controller.last_command()->rpy[0], 0.7);  // it got as far as a solution goes
}

TEST(ControllerGuard, RefusesACommandedTiltOutsideTheLimit) {
  auto controller = started_at(Eigen::Vector3d::Zero());
  auto command = *controller.step(Eigen::Vector3d::Zero(), kDt);
  ASSERT_TRUE(controller.guard(command));
  command.rpy = Eigen::Vector3d(0.6, 0.37, 0.0);  // tilt 0.705 > 0.7
  const auto refused = controller.guard(command);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, CycleErrc::kOutsideLimit);
  command.rpy = Eigen::Vector3d(0.0, 0.0, 6.3);  // beyond the yaw range, 6.283185
  ASSERT_FALSE(controller.guard(command));
  EXPECT_EQ(controller.guard(command).error().code, CycleErrc::kOutsideLimit);
}

TEST(ControllerGuard, RefusesANonFinitePoseThetaOrMotorField) {
  auto controller = started_at(Eigen::Vector3d::Zero());
  const auto good = *controller.step(Eigen::Vector3d::Zero(), kDt);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expect_non_finite = [&](CycleCommand command, int motor) {
    const auto refused = controller.guard(command);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, CycleErrc::kNonFinite);
    EXPECT_EQ(refused.error().motor, motor);
  };
  CycleCommand c = good;
  c.rpy[1] = nan;
  expect_non_finite(c, -1);
  c = good;
  c.theta[2] = nan;
  expect_non_finite(c, -1);
  c = good;
  c.motors[2].position = nan;
  expect_non_finite(c, 2);
  c = good;
  c.motors[0].velocity = -std::numeric_limits<double>::infinity();
  expect_non_finite(c, 0);
  c = good;
  c.motors[1].kp = nan;
  expect_non_finite(c, 1);
}

TEST(ControllerGuard, RefusesEachMotorJustBeyondItsRangeAndPassesItAtTheEnd) {
  auto controller = started_at(Eigen::Vector3d::Zero());
  const auto good = *controller.step(Eigen::Vector3d::Zero(), kDt);
  for (int i = 0; i < 3; ++i) {
    for (const double sign : {1.0, -1.0}) {
      CycleCommand c = good;
      c.motors[i].position = sign * 12.57;
      EXPECT_TRUE(controller.guard(c)) << "motor " << i;
      c.motors[i].position = sign * 12.5701;
      const auto refused = controller.guard(c);
      ASSERT_FALSE(refused) << "motor " << i;
      EXPECT_EQ(refused.error().code, CycleErrc::kMotorOutOfRange);
      EXPECT_EQ(refused.error().motor, i);
    }
  }
}

}  // namespace
}  // namespace bytewrist::control
