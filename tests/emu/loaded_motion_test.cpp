// Three motors stepped together under the platform's load.
#include "bytewrist/emu/loaded_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace bytewrist::emu {
namespace {

namespace kin = kinematics;

const kin::Kinematics kKinematics = *kin::Kinematics::create(kin::Geometry{});
const kin::ActuationMap kNested = kin::ActuationMap::nested();

Eigen::Vector3d motors_at(const Eigen::Vector3d& rpy) {
  return kNested.motor_from_theta(kKinematics.inverse(rpy)->theta);
}

// Three motors with their physics, stepped by a LoadedMotion as the emulator does.
struct Wrist {
  Wrist(const LoadParams& load, const PhysicsParams& physics, const Eigen::Vector3d& q)
      : motion(*PlatformLoad::create(kKinematics, kNested, load)),
        motors{MotorPhysics{physics}, MotorPhysics{physics}, MotorPhysics{physics}} {
    for (int i = 0; i < 3; ++i) motors[i].set_position(q[i]);
  }
  // One step with these drive torques; false where the step fell back to the uncoupled motors.
  bool step(const Eigen::Vector3d& torque) {
    const auto v =
        motion.velocities({&motors[0].state(), &motors[1].state(), &motors[2].state()},
                          {&motors[0].params(), &motors[1].params(), &motors[2].params()}, torque);
    for (int i = 0; i < 3; ++i)
      v ? motors[i].take_step(torque[i], (*v)[i]) : motors[i].integrate(torque[i]);
    return v.has_value();
  }
  Eigen::Vector3d q() const {
    return {motors[0].state().position, motors[1].state().position, motors[2].state().position};
  }
  Eigen::Vector3d v() const {
    return {motors[0].state().velocity, motors[1].state().velocity, motors[2].state().velocity};
  }
  double energy() const {
    const auto terms = motion.load().at(q());
    const Eigen::Matrix3d m =
        terms->mass + motors[0].params().inertia * Eigen::Matrix3d::Identity();
    return 0.5 * v().dot(m * v()) + terms->potential;
  }
  LoadedMotion motion;
  std::array<MotorPhysics, 3> motors;
};

PhysicsParams frictionless(double step = 1e-4) {
  PhysicsParams physics;
  physics.viscous = 0;
  physics.coulomb = 0;
  physics.step = step;
  return physics;
}

// A wrist hanging from its base (gravity along the base's +z): the tool below the ball centre, a
// pendulum about home.
LoadParams hanging() {
  LoadParams load;
  load.gravity = {0, 0, 9.81};
  return load;
}

// The largest change of the total energy over 1 s of free swinging from a 0.3 rad tilt, as a share
// of the swing's energy; `roll_crossings` counts the roll's sign changes.
double energy_drift(double step, int* roll_crossings = nullptr) {
  Wrist wrist(hanging(), frictionless(step), motors_at({0.3, 0.0, 0.0}));
  const double start = wrist.energy();
  const double bottom = wrist.motion.load().at(motors_at({0, 0, 0}))->potential;
  double drift = 0;
  double last_roll = 0.3;
  const long steps = std::lround(1.0 / step);
  for (long k = 0; k < steps; ++k) {
    EXPECT_TRUE(wrist.step(Eigen::Vector3d::Zero()));
    drift = std::max(drift, std::abs(wrist.energy() - start));
    const double roll = wrist.motion.last()->fk.rpy[0];
    if (roll_crossings && std::signbit(roll) != std::signbit(last_roll)) ++*roll_crossings;
    last_roll = roll;
  }
  return drift / (start - bottom);
}

TEST(LoadedMotion, AReleasedPlatformSwingsAndKeepsItsEnergyToTheIntegratorsOrder) {
  int crossings = 0;
  const double drift = energy_drift(1e-4, &crossings);
  EXPECT_GE(crossings, 2);  // it swings through home and back
  EXPECT_LT(drift, 1e-3);
  // First order: half the step, about half the drift.
  const double finer = energy_drift(0.5e-4);
  EXPECT_LT(finer, 0.6 * drift);
  EXPECT_GT(finer, 0.4 * drift);
}

// Without mass the load adds nothing: the coupled step is MotorPhysics' own, friction included.
TEST(LoadedMotion, AMasslessLoadMovesTheMotorsAsTheUncoupledModelDoes) {
  LoadParams none;
  none.mass = 0;
  none.inertia = Eigen::Vector3d::Zero();
  const Eigen::Vector3d start = motors_at({0.1, 0.2, 0.0});
  Wrist wrist(none, PhysicsParams{}, start);
  std::array<MotorPhysics, 3> alone{MotorPhysics{PhysicsParams{}}, MotorPhysics{PhysicsParams{}},
                                    MotorPhysics{PhysicsParams{}}};
  const Eigen::Vector3d target = start + Eigen::Vector3d(0.3, -0.2, 0.1);
  for (int i = 0; i < 3; ++i) alone[i].set_position(start[i]);
  for (int k = 0; k < 5000; ++k) {
    Eigen::Vector3d torque;
    for (int i = 0; i < 3; ++i) {
      const TorqueCommand hold{target[i], 0, 20, 0.4, 0, 5.5};
      torque[i] = wrist.motors[i].torque_of(hold);
      alone[i].integrate(alone[i].torque_of(hold));
    }
    ASSERT_TRUE(wrist.step(torque));
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(wrist.motors[i].state().position, alone[i].state().position, 1e-12) << i;
    EXPECT_NEAR(wrist.motors[i].state().velocity, alone[i].state().velocity, 1e-12) << i;
  }
  EXPECT_NEAR(wrist.motors[1].state().position, target[1], 0.002);  // it did move there
}

// A drive holding a pose against gravity settles where its torque cancels gravity's.
TEST(LoadedMotion, AHeldPoseSettlesWithTheDriveTorqueCancellingGravity) {
  PhysicsParams physics;
  physics.coulomb = 0;  // no stiction: the balance is exact
  LoadParams load;
  load.gravity = {-9.81, 0, 0};
  const Eigen::Vector3d target = motors_at({0.2, -0.3, 0.0});
  Wrist wrist(load, physics, target);
  for (int k = 0; k < 20000; ++k) {
    Eigen::Vector3d torque;
    for (int i = 0; i < 3; ++i) {
      torque[i] = wrist.motors[i].torque_of({target[i], 0, 20, 0.4, 0, 5.5});
    }
    ASSERT_TRUE(wrist.step(torque));
  }
  const Eigen::Vector3d gravity = wrist.motion.load().at(wrist.q())->gravity_torque;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(wrist.motors[i].state().torque, -gravity[i], 1e-9) << i;
    EXPECT_NEAR(wrist.q()[i], target[i] + gravity[i] / 20, 1e-9) << i;  // the PD law's sag
  }
  EXPECT_GT(gravity.norm(), 0.03);
}

TEST(LoadedMotion, PositionsWithoutAPoseStepTheMotorsUncoupledAndAreCounted) {
  Wrist wrist(LoadParams{}, PhysicsParams{}, motors_at({0, 0, 0}));
  ASSERT_TRUE(wrist.step(Eigen::Vector3d::Zero()));
  wrist.motors[1].set_position(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(wrist.step(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_EQ(wrist.motion.uncoupled_steps(), 1u);
  EXPECT_FALSE(wrist.motion.last().has_value());
  EXPECT_GT(wrist.motors[0].state().velocity, 0.0);  // stepped on its own inertia, finite
  EXPECT_TRUE(std::isfinite(wrist.motors[0].state().position));
}

}  // namespace
}  // namespace bytewrist::emu
