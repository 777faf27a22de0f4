// A setpoint's time-to-live, pure (time comes in): a setpoint sent with a ttl and followed by no
// newer one within it has expired, and stays so until a newer one comes. The first check that
// finds it expired says so apart, once: the loop then takes where the command comes to rest when
// braking at that moment as its target, and holds it (the dead-man of a setpoint stream).
#pragma once

#include <chrono>
#include <cstdint>

#include "bytewrist/base/time.hpp"

namespace bytewrist::control {

class SetpointExpiry {
 public:
  enum class Verdict {
    live,         // no ttl, or within it
    expires_now,  // the ttl ran out since the last check: come to rest from here
    expired,      // ran out before: keep resting
  };

  // The newest setpoint (its order, arrival and ttl, 0: none) at `now`: expired once `now` is
  // more than ttl after its arrival.
  Verdict check(std::uint64_t sequence, MonotonicTime stamp, std::chrono::nanoseconds ttl,
                MonotonicTime now) noexcept;

 private:
  std::uint64_t sequence_ = 0;  // the setpoint checked last
  bool expired_ = false;
};

}  // namespace bytewrist::control
