#include "bytewrist/control/setpoint_expiry.hpp"

namespace bytewrist::control {

SetpointExpiry::Verdict SetpointExpiry::check(std::uint64_t sequence, MonotonicTime stamp,
                                              std::chrono::nanoseconds ttl,
                                              MonotonicTime now) noexcept {
  if (sequence != sequence_) {  // a newer setpoint: it lives until its own ttl runs out
    sequence_ = sequence;
    expired_ = false;
  }
  if (expired_) return Verdict::expired;
  if (ttl <= std::chrono::nanoseconds{0} || now - stamp <= ttl) return Verdict::live;
  expired_ = true;
  return Verdict::expires_now;
}

}  // namespace bytewrist::control
