#include "bytewrist/loop/trajectory_exchange.hpp"

namespace bytewrist::loop {

bool TrajectoryExchange::Ring::push(std::uint8_t plan) noexcept {
  const std::size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail - head_.load(std::memory_order_acquire) == kPlans) return false;
  slots_[tail % kPlans] = plan;
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

bool TrajectoryExchange::Ring::pop(std::uint8_t& plan) noexcept {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head == tail_.load(std::memory_order_acquire)) return false;
  plan = slots_[head % kPlans];
  head_.store(head + 1, std::memory_order_release);
  return true;
}

TrajectoryExchange::TrajectoryExchange()
    : plans_(std::make_unique<std::array<control::Trajectory, kPlans>>()) {
  for (std::size_t i = 0; i < kPlans; ++i) released_.push(static_cast<std::uint8_t>(i));
}

std::uint8_t TrajectoryExchange::number_of(const control::Trajectory* plan) const noexcept {
  return static_cast<std::uint8_t>(plan - plans_->data());
}

control::Trajectory* TrajectoryExchange::acquire() noexcept {
  if (spare_ == nullptr) {
    std::uint8_t plan = 0;
    if (released_.pop(plan)) spare_ = &(*plans_)[plan];
  }
  return spare_;
}

void TrajectoryExchange::submit(control::Trajectory* plan) noexcept {
  if (plan == spare_) spare_ = nullptr;
  submitted_.push(number_of(plan));
}

control::Trajectory* TrajectoryExchange::take() noexcept {
  std::uint8_t plan = 0;
  return submitted_.pop(plan) ? &(*plans_)[plan] : nullptr;
}

void TrajectoryExchange::release(control::Trajectory* plan) noexcept {
  released_.push(number_of(plan));
}

}  // namespace bytewrist::loop
