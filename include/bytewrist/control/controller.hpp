// The controller cycle, pure (no I/O, no clocks: dt comes in): from the newest target orientation
// to the three operation-control commands, and from measured motor positions to the measured pose.
//   target ─clamp─► shaper (rate/acceleration limits) ─► IK (multi-turn, near the last theta)
//          ─► velocity feed-forward θ̇ = B⁻¹·A·ω ─► actuation map ─► per-motor command (Kp, Kd)
//          ─► last guard (finite, inside the workspace limit, inside the motor's encodable range)
//          ─► bus guard: the three frames of a cycle reach the drives one at a time, and a drive
//             whose frame is late keeps the position it has; every mix of the new positions with
//             those on the bus must be a pose inside the limit too, else the step is shortened
//             (in motor space) until every mix is, or held. A wrist enabled just past the limit
//             (where gravity left it) is brought back in, no mix further out than it was.
// Nothing leaves step() unless it passed the guard; a failure is a typed CycleError, never a NaN.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/control/settings.hpp"
#include "bytewrist/control/shaping.hpp"
#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/workspace.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/models.hpp"

namespace bytewrist::control {

enum class ControllerSetupErrc : std::uint8_t {
  kGeometry,      // the geometry fails its design relations (geometry error attached)
  kUnknownModel,  // a motor's model is none the codec knows
  kActuation,     // the actuation map cannot be built (actuation error attached)
  kWorkspace,     // the workspace limits are unusable (workspace error attached)
};

struct ControllerSetupError {
  ControllerSetupErrc code = ControllerSetupErrc::kGeometry;
  int motor = -1;  // kUnknownModel: 0..2
  kinematics::GeometryError geometry{};
  kinematics::ActuationError actuation{};
  kinematics::WorkspaceError workspace{};

  // e.g. "motors[1].model: unknown RobStride model (RS00..RS06, EL05)"
  std::string message() const;
};

enum class CycleErrc : std::uint8_t {
  kIkFailed,         // the shaped pose has no IK solution (kinematics error attached)
  kFeedForward,      // the inverse velocity map failed (singular)
  kNonFinite,        // the guard found a NaN or an infinity in a command
  kOutsideLimit,     // the guard found the commanded tilt outside the workspace radius
  kMotorOutOfRange,  // the guard found a motor position beyond the model's encodable range
};

struct CycleError {
  CycleErrc code = CycleErrc::kNonFinite;
  int motor = -1;
  kinematics::KinematicsError kinematics{};
  std::string message() const;
};

struct MeasuredPose {
  Eigen::Vector3d motor = Eigen::Vector3d::Zero();  // measured motor positions (rad)
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();  // through the inverse actuation map
  kinematics::FkSolution fk;                        // fk.rpy: the measured orientation
};

enum class PlausibilityErrc : std::uint8_t {
  kNoSolution,        // FK fails on the measured positions (kinematics error attached)
  kOutsideWorkspace,  // FK converges, but the tilt is beyond the limit (+ tolerance)
  kNearSingularity,   // FK converges, but too close to a parallel singularity
};

struct PlausibilityError {
  PlausibilityErrc code = PlausibilityErrc::kNoSolution;
  kinematics::KinematicsError kinematics{};
  double value = 0.0;  // tilt or conditioning
  std::string message() const;
};

struct CycleCommand {
  std::array<robstride::OperationCommand, 3> motors{};
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       // commanded (shaped) orientation
  Eigen::Vector3d rpy_rate = Eigen::Vector3d::Zero();  // its rate (the feed-forward source)
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();
};

class Controller {
 public:
  // A measured tilt this far beyond the radius is a kinematic inconsistency (tracking overshoot
  // near the limit stays well below it).
  static constexpr double kMeasuredTiltTolerance = 0.05;
  // While the drives hold a pose past the limit (enabled there), how much further out than that
  // pose a mix of the way back in may be: a step's worth, so that the way back is never held.
  static constexpr double kRecoveryTiltStep = 0.005;
  // Below this 1/cond the measured pose is too close to a singularity to trust.
  static constexpr double kMinConditioning = 0.2;

  static Expected<Controller, ControllerSetupError> create(const ControllerSettings& settings);

  // FK of measured motor positions, warm-started from the previous measurement (cold when none
  // or when the warm start fails). The result is kept as the latest measurement.
  Expected<MeasuredPose, PlausibilityError> measure(
      const Eigen::Vector3d& motor_positions) noexcept;
  const std::optional<MeasuredPose>& measured() const noexcept { return measured_; }

  // Restarts the command path at the latest measured pose, at rest: the first command after this
  // equals the measured pose. Returns false when there is no measurement.
  bool start_from_measured() noexcept;

  // One cycle: shape towards `target` (clamped again here), moving at `target_rate` (a
  // trajectory's; zero for a setpoint), solve, feed forward, guard.
  Expected<CycleCommand, CycleError> step(const Eigen::Vector3d& target, double dt) noexcept {
    return step(target, Eigen::Vector3d::Zero(), dt);
  }
  Expected<CycleCommand, CycleError> step(const Eigen::Vector3d& target,
                                          const Eigen::Vector3d& target_rate, double dt) noexcept;

  // The shaped pose now, and where it comes to rest when braking now (the "ramp to hold" target).
  const Eigen::Vector3d& shaped_pose() const noexcept { return shaper_.pose(); }
  const Eigen::Vector3d& shaped_rate() const noexcept { return shaper_.rate(); }
  Eigen::Vector3d stopping_pose() const noexcept { return shaper_.stopping_pose(); }
  bool at_rest() const noexcept { return shaper_.at_rest(); }
  // How far the last step stayed behind its target, held back by the rate and acceleration
  // limits (rad; 0 when it followed the target).
  double lag() const noexcept { return shaper_.lag(); }

  // The loop sent the last command's operation frames to the motors marked: those positions are
  // on the bus now (the others keep theirs).
  void sent(const std::array<bool, 3>& motors) noexcept;
  // How many steps the bus guard shortened or held since the start (each a mix of the new
  // positions with those on the bus that would have left the limit).
  std::uint64_t steps_shortened() const noexcept { return steps_shortened_; }

  // The damping command for the safe state: no stiffness, the configured damping, zero velocity,
  // the last commanded position (or the measured one before any command).
  std::array<robstride::OperationCommand, 3> damping_command() const noexcept;

  // The last guard, which every command of step() passes: finite (pose, theta, every motor's
  // fields), inside the workspace limit, every motor inside its model's encodable range. Public so
  // that each of its refusals can be shown, also those step()'s own shaping keeps from it.
  Status<CycleError> guard(const CycleCommand& command) const noexcept;

  // Run-time gains of motor 0..2 (validated by the caller): the next step() commands them, and
  // damping_command() damps with the new kd.
  void set_gains(int motor, double kp, double kd) noexcept {
    motors_[static_cast<std::size_t>(motor)].kp = kp;
    motors_[static_cast<std::size_t>(motor)].kd = kd;
  }
  const MotorSettings& gains(int motor) const noexcept {
    return motors_[static_cast<std::size_t>(motor)];
  }

  const kinematics::Workspace& workspace() const noexcept { return workspace_; }
  const std::optional<CycleCommand>& last_command() const noexcept { return last_; }

 private:
  Controller(const ControllerSettings& settings, kinematics::Kinematics kinematics,
             kinematics::ActuationMap actuation, kinematics::Workspace workspace,
             std::array<robstride::ModelRanges, 3> ranges);

  // The bus guard: `command` as is when every mix with bus_ is inside the limit, else shortened
  // towards bus_ (the largest fraction of its step for which every mix is).
  void keep_every_bus_mix_inside(CycleCommand& command) noexcept;
  bool every_mix_inside(const Eigen::Vector3d& motors, double tilt_limit) const noexcept;
  bool inside(const Eigen::Vector3d& motors, double tilt_limit) const noexcept;
  // The tilt every mix must stay below, for a bus at `bus_pose`: the limit, or past it the bus's
  // own tilt and a step.
  double recovery_bound(const kinematics::FkSolution& bus_pose) const noexcept;

  std::array<MotorSettings, 3> motors_;
  kinematics::Kinematics kinematics_;
  kinematics::ActuationMap actuation_;
  kinematics::Workspace workspace_;
  std::array<robstride::ModelRanges, 3> ranges_;
  bool velocity_feedforward_;
  SetpointShaper shaper_;
  std::optional<MeasuredPose> measured_;
  std::optional<CycleCommand> last_;
  Eigen::Vector3d theta_ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bus_ = Eigen::Vector3d::Zero();   // the positions the drives have been sent
  std::optional<kinematics::FkSolution> bus_pose_;  // their pose (none when FK failed)
  // The bus guard's bound on every mix's tilt: the workspace radius, or for a wrist enabled past
  // it the tilt there and a step, lowered as the bus comes in, never raised until the next enable.
  double mix_tilt_limit_;
  std::uint64_t steps_shortened_ = 0;
};

}  // namespace bytewrist::control
