#include "bytewrist/loop/target_source.hpp"

#include "bytewrist/control/shaping.hpp"

namespace bytewrist::loop {

void TargetSource::begin(const Eigen::Vector3d& hold) {
  hold_ = hold;
  setpoint_ = setpoints_.read_or(setpoint_);
}

void TargetSource::restart_at(const Eigen::Vector3d& pose) {
  enable_sequence_ = setpoints_.read_or(setpoint_).sequence;
  hold_ = pose;
  target_ = pose;
}

void TargetSource::update(const control::Decision& decision, MonotonicTime now,
                          const kinematics::Workspace& workspace,
                          const control::TrajectorySample& command, const Eigen::Vector3d& rest) {
  setpoint_ = setpoints_.read_or(setpoint_);
  setpoint_stale_ = setpoint_.sequence == 0 || now - setpoint_.stamp > stale_;
  setpoint_expired_ = false;
  if (decision.follows_requests && setpoint_.sequence > enable_sequence_) {
    using Verdict = control::SetpointExpiry::Verdict;
    const Verdict verdict = expiry_.check(setpoint_.sequence, setpoint_.stamp, setpoint_.ttl, now);
    if (verdict == Verdict::live) {
      const Eigen::Vector3d rpy(setpoint_.rpy[0], setpoint_.rpy[1], setpoint_.rpy[2]);
      if (auto clamped = control::clamp_setpoint(workspace, rpy)) target_ = clamped->rpy;
    } else {
      // Taken once, when the ttl runs out, and held: the command brakes to rest from there.
      if (verdict == Verdict::expires_now) target_ = rest;
      setpoint_expired_ = true;
    }
  }
  follow_trajectory(decision.follows_requests, now, command);
}

void TargetSource::follow_trajectory(bool allowed, MonotonicTime now,
                                     const control::TrajectorySample& command) {
  control::ReleasedPlans released;
  while (control::Trajectory* plan = exchange_.take()) {
    if (!allowed) {
      exchange_.release(plan);  // refused while not following requests
      continue;
    }
    queue_.offer(plan, setpoint_.sequence, released);
    give_back(released);
  }
  target_rate_.setZero();
  reference_now_.reset();
  if (!allowed) {
    queue_.clear(released);
    give_back(released);
    return;
  }
  queue_.end_before(setpoint_.sequence, released);
  // The command sent now acts over the next period and is seen a period later: the trajectory is
  // followed one period ahead (docs/trajectories.md, "The delay model").
  const auto reference = queue_.advance(now, now + period_, command, released);
  give_back(released);
  if (!reference) return;
  if (reference->ahead) {
    target_ = reference->ahead->rpy;
    target_rate_ = reference->ahead->rate;
  }
  reference_now_ = reference->now;
}

void TargetSource::give_back(control::ReleasedPlans& released) {
  for (std::size_t i = 0; i < released.count; ++i) exchange_.release(released.plans[i]);
  released.count = 0;
}

}  // namespace bytewrist::loop
