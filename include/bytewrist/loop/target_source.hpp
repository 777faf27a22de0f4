// Where the loop's target comes from each cycle: the pose held since the enable, the newest
// setpoint (only one that arrived after the enable moves the wrist; a stale one is held, which is
// not a fault; one whose ttl ran out with no newer one has the command come to rest where it
// brakes to from that cycle, control/setpoint_expiry.hpp), or the trajectory followed
// (control::TrajectoryQueue, fed from the exchange and sampled one period ahead:
// docs/trajectories.md, "The delay model"). It follows what the supervisor's decision allows:
// setpoints and trajectories only while it says so, every plan handed back to the exchange
// otherwise.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/control/setpoint_expiry.hpp"
#include "bytewrist/control/supervisor.hpp"
#include "bytewrist/control/trajectory_queue.hpp"
#include "bytewrist/kinematics/workspace.hpp"
#include "bytewrist/loop/setpoint_slot.hpp"
#include "bytewrist/loop/trajectory_exchange.hpp"

namespace bytewrist::loop {

class TargetSource {
 public:
  TargetSource(std::chrono::nanoseconds period, std::chrono::nanoseconds setpoint_stale,
               SetpointSlot& setpoints, TrajectoryExchange& trajectories)
      : period_(period), stale_(setpoint_stale), setpoints_(setpoints), exchange_(trajectories) {}

  // Start-up: the pose to hold, and the setpoint already there (it predates everything).
  void begin(const Eigen::Vector3d& hold);
  // An enable restarts the command path at `pose`: held, and only newer setpoints move it.
  void restart_at(const Eigen::Vector3d& pose);
  // The shutdown ramp heads for `pose`.
  void head_for(const Eigen::Vector3d& pose) { target_ = pose; }

  // This cycle's target at `now`, as `decision` allows; `command` is where the command is (the
  // shaped pose and rate), where a trajectory takes over when none was followed; `rest` where it
  // comes to rest when braking now, the target once a setpoint's ttl runs out.
  void update(const control::Decision& decision, MonotonicTime now,
              const kinematics::Workspace& workspace, const control::TrajectorySample& command,
              const Eigen::Vector3d& rest);

  const Eigen::Vector3d& hold() const noexcept { return hold_; }
  const Eigen::Vector3d& target() const noexcept { return target_; }
  // The target's rate: a trajectory's; zero for a setpoint.
  const Eigen::Vector3d& target_rate() const noexcept { return target_rate_; }
  // The trajectory at the cycle's own time (none when none is followed).
  const std::optional<Eigen::Vector3d>& reference_now() const noexcept { return reference_now_; }
  const Setpoint& setpoint() const noexcept { return setpoint_; }
  bool setpoint_stale() const noexcept { return setpoint_stale_; }
  // The newest setpoint's ttl ran out with no newer one: the wrist rests (while following
  // requests).
  bool setpoint_expired() const noexcept { return setpoint_expired_; }
  const control::TrajectoryQueue& trajectories() const noexcept { return queue_; }

 private:
  void follow_trajectory(bool allowed, MonotonicTime now, const control::TrajectorySample& command);
  // Returns the released plans to the exchange and empties the list.
  void give_back(control::ReleasedPlans& released);

  std::chrono::nanoseconds period_;
  std::chrono::nanoseconds stale_;
  SetpointSlot& setpoints_;
  TrajectoryExchange& exchange_;
  control::TrajectoryQueue queue_;
  Setpoint setpoint_{};
  bool setpoint_stale_ = false;
  control::SetpointExpiry expiry_;
  bool setpoint_expired_ = false;
  std::uint64_t enable_sequence_ = 0;  // setpoints up to this one predate the enable: ignored
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_rate_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> reference_now_;
};

}  // namespace bytewrist::loop
