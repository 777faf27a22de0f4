// The hand-over of trajectories from the socket thread to the real-time loop, without a lock and
// without allocation on the loop's side: a fixed pool of plans, each owned by one side at a time.
// The socket thread builds into a free plan and submits it; the loop takes the submitted plans in
// order and releases those it is done with. Two single-producer, single-consumer rings of plan
// numbers carry the ownership; neither ring can fill, as each holds at most every plan.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "bytewrist/control/trajectory.hpp"
#include "bytewrist/control/trajectory_queue.hpp"

namespace bytewrist::loop {

class TrajectoryExchange {
 public:
  // Plans submitted and not yet taken: a client that catches up after a stall sends its overdue
  // chunks back to back, faster than the loop's cycle takes them.
  static constexpr std::size_t kInFlight = 4;
  // The loop follows one and keeps up to kMaxWaitingTrajectories waiting; the socket thread
  // builds one.
  static constexpr std::size_t kPlans = control::kMaxWaitingTrajectories + 2 + kInFlight;

  TrajectoryExchange();

  // Socket thread. A free plan to build into (nullptr: all are in use); one acquired and not
  // submitted (its build failed) is simply acquired again next time.
  control::Trajectory* acquire() noexcept;
  void submit(control::Trajectory* plan) noexcept;

  // Loop. The next submitted plan (nullptr: none), and the return of one it no longer needs.
  control::Trajectory* take() noexcept;
  void release(control::Trajectory* plan) noexcept;

 private:
  class Ring {
   public:
    bool push(std::uint8_t plan) noexcept;
    bool pop(std::uint8_t& plan) noexcept;

   private:
    std::array<std::uint8_t, kPlans> slots_{};
    std::atomic<std::size_t> head_{0}, tail_{0};  // pop at head, push at tail
  };

  std::uint8_t number_of(const control::Trajectory* plan) const noexcept;

  std::unique_ptr<std::array<control::Trajectory, kPlans>> plans_;  // large: on the heap
  Ring submitted_, released_;
  control::Trajectory* spare_ = nullptr;  // acquired by the socket thread, not submitted
};

}  // namespace bytewrist::loop
