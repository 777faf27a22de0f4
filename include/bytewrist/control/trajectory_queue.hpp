// The trajectories the loop follows, pure (times come in; no clock, no I/O): the one followed and
// those waiting for their start, in order of start.
//   offer()   a new plan: it replaces, from its start on, every waiting one that would start at or
//             after it; a waiting list already full gives up its newest member to it (the one it
//             follows directly, whose stretch the one before it then covers), so a stream of
//             chunks that runs ahead is never refused for lack of room.
//   end_before() a setpoint ends every trajectory sent before it.
//   advance() takes over every waiting plan due by `ahead`, each joined onto the reference followed
//             so far (or the command, when none was followed), and samples the one followed.
// Plans the queue no longer needs are handed back in a ReleasedPlans list, which the caller
// returns to where the plans came from (the loop: the trajectory exchange).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/control/trajectory.hpp"

namespace bytewrist::control {

// How many plans may wait for their start at once.
inline constexpr std::size_t kMaxWaitingTrajectories = 6;

// The plans one call released: at most the followed one and every waiting one, and the offered.
struct ReleasedPlans {
  std::array<Trajectory*, kMaxWaitingTrajectories + 2> plans{};
  std::size_t count = 0;
  void add(Trajectory* plan) noexcept { plans[count++] = plan; }
};

// What the followed trajectory asks of this cycle.
struct TrajectoryReference {
  // At the time the command takes effect (the target and its rate), and at the cycle's own time.
  std::optional<TrajectorySample> ahead;
  std::optional<Eigen::Vector3d> now;
};

class TrajectoryQueue {
 public:
  // Takes `plan` unless `newest_setpoint` (the order of the newest setpoint) is newer than it.
  void offer(Trajectory* plan, std::uint64_t newest_setpoint, ReleasedPlans& released) noexcept;
  // Ends the followed and the waiting trajectories older than setpoint `newest_setpoint`.
  void end_before(std::uint64_t newest_setpoint, ReleasedPlans& released) noexcept;
  // Releases every plan.
  void clear(ReleasedPlans& released) noexcept;

  // At cycle time `now`, the command taking effect at `ahead`: switches to every waiting plan due
  // by `ahead` (the reference followed so far at `ahead`, or `command` when there is none, is
  // where each takes over) and samples the one followed; nothing when none is followed.
  std::optional<TrajectoryReference> advance(MonotonicTime now, MonotonicTime ahead,
                                             const TrajectorySample& command,
                                             ReleasedPlans& released) noexcept;

  const Trajectory* followed() const noexcept { return followed_; }
  const Trajectory* first_waiting() const noexcept {
    return waiting_count_ > 0 ? waiting_[0] : nullptr;
  }
  std::size_t waiting() const noexcept { return waiting_count_; }

 private:
  Trajectory* followed_ = nullptr;
  std::array<Trajectory*, kMaxWaitingTrajectories> waiting_{};
  std::size_t waiting_count_ = 0;
};

}  // namespace bytewrist::control
