// Requests from the socket thread to the real-time loop (enable, disable, clear_fault) and the
// loop's verdict back. One request is in flight at a time: clients serialise on a mutex the loop
// never takes; the loop picks the request up with one atomic load and answers through a seqlock, so
// it never waits on the socket side.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>

#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/control/fault_policy.hpp"
#include "bytewrist/loop/seqlock.hpp"

namespace bytewrist::loop {

struct RequestResult {
  std::uint64_t sequence = 0;  // the request this answers
  control::Verdict verdict = control::Verdict::refused;
  control::DaemonState state = control::DaemonState::starting;  // after the request
  bool has_cause = false;  // refused because this fault is still present
  control::FaultReason cause{};
};

class RequestMailbox {
 public:
  // Socket side: posts `request` and waits (polling, at most `timeout_ms`) for the loop's answer;
  // empty when the loop did not answer in time.
  std::optional<RequestResult> submit(control::Request request, int timeout_ms);
  // submit() without the wait, for a caller that cycles the loop itself (the loop's unit tests, on
  // injected time, with no second thread and no clock): post() returns the request's sequence and
  // answer_to() is the loop's answer once it has given one. Not serialised with other clients.
  std::uint64_t post(control::Request request);
  std::optional<RequestResult> answer_to(std::uint64_t sequence) const;

  // Loop side, never blocking: the pending request, if any.
  bool take(control::Request& request, std::uint64_t& sequence) noexcept;
  void answer(const RequestResult& result) noexcept { answers_.store(result); }

 private:
  std::mutex clients_;
  std::uint64_t next_ = 0;                // guarded by clients_ in submit()
  std::atomic<std::uint64_t> posted_{0};  // sequence << 8 | request
  std::uint64_t taken_ = 0;               // loop only
  Seqlock<RequestResult> answers_;
};

}  // namespace bytewrist::loop
