#include "bytewrist/loop/request_mailbox.hpp"
#include "bytewrist/rt/clock.hpp"

#include <chrono>
#include <thread>

namespace bytewrist::loop {

std::optional<RequestResult> RequestMailbox::submit(control::Request request, int timeout_ms) {
  std::lock_guard<std::mutex> lock(clients_);
  const std::uint64_t sequence = post(request);
  const auto deadline = rt::now() + std::chrono::milliseconds(timeout_ms);
  while (rt::now() < deadline) {
    if (auto result = answer_to(sequence)) return result;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return std::nullopt;
}

std::uint64_t RequestMailbox::post(control::Request request) {
  const std::uint64_t sequence = ++next_;
  posted_.store(sequence << 8 | static_cast<std::uint8_t>(request), std::memory_order_release);
  return sequence;
}

std::optional<RequestResult> RequestMailbox::answer_to(std::uint64_t sequence) const {
  const RequestResult result = answers_.load();
  if (result.sequence != sequence) return std::nullopt;
  return result;
}

bool RequestMailbox::take(control::Request& request, std::uint64_t& sequence) noexcept {
  const std::uint64_t posted = posted_.load(std::memory_order_acquire);
  const std::uint64_t posted_sequence = posted >> 8;
  if (posted_sequence == taken_) return false;
  taken_ = posted_sequence;
  sequence = posted_sequence;
  request = static_cast<control::Request>(posted & 0xFF);
  return true;
}

}  // namespace bytewrist::loop
