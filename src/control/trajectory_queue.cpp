#include "bytewrist/control/trajectory_queue.hpp"

#include <algorithm>

namespace bytewrist::control {

void TrajectoryQueue::offer(Trajectory* plan, std::uint64_t newest_setpoint,
                            ReleasedPlans& released) noexcept {
  if (newest_setpoint > plan->order()) {
    released.add(plan);  // ended by a newer setpoint before it arrived
    return;
  }
  // It replaces, from its start on, every waiting one that would start at or after it.
  while (waiting_count_ > 0 && waiting_[waiting_count_ - 1]->start() >= plan->start()) {
    released.add(waiting_[--waiting_count_]);
  }
  if (waiting_count_ == waiting_.size()) released.add(waiting_[--waiting_count_]);
  waiting_[waiting_count_++] = plan;
}

void TrajectoryQueue::end_before(std::uint64_t newest_setpoint, ReleasedPlans& released) noexcept {
  if (followed_ && newest_setpoint > followed_->order()) {
    released.add(followed_);
    followed_ = nullptr;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < waiting_count_; ++i) {
    if (newest_setpoint > waiting_[i]->order()) {
      released.add(waiting_[i]);
    } else {
      waiting_[kept++] = waiting_[i];
    }
  }
  waiting_count_ = kept;
}

void TrajectoryQueue::clear(ReleasedPlans& released) noexcept {
  if (followed_) released.add(followed_);
  followed_ = nullptr;
  for (std::size_t i = 0; i < waiting_count_; ++i) released.add(waiting_[i]);
  waiting_count_ = 0;
}

std::optional<TrajectoryReference> TrajectoryQueue::advance(MonotonicTime now, MonotonicTime ahead,
                                                            const TrajectorySample& command,
                                                            ReleasedPlans& released) noexcept {
  // Where the one followed before this cycle's take-overs was at `now` (sampled only when one
  // takes over).
  std::optional<TrajectorySample> before;
  bool took_over = false;
  while (waiting_count_ > 0 && waiting_[0]->start() <= ahead) {
    Trajectory* next = waiting_[0];
    std::copy(waiting_.begin() + 1, waiting_.begin() + waiting_count_, waiting_.begin());
    --waiting_count_;
    TrajectorySample from = command;
    if (followed_) {
      if (!took_over) before = followed_->sample(now);
      if (const auto followed = followed_->sample(ahead)) from = *followed;
      released.add(followed_);
    }
    took_over = true;
    next->join_from(ahead, from);
    followed_ = next;
  }
  if (!followed_) return std::nullopt;
  TrajectoryReference out;
  out.ahead = followed_->sample(ahead);
  if (const auto reference = followed_->sample(now)) {
    out.now = reference->rpy;
  } else if (before) {
    out.now = before->rpy;  // the cycle of a take-over: the old one still rules now
  }
  return out;
}

}  // namespace bytewrist::control
