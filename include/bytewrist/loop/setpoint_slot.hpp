// The hand-over of setpoints from the socket thread(s) to the real-time loop: latest value wins.
// Writers (any number, never the loop) serialise among themselves on a mutex the loop never takes;
// the loop reads the newest value without waiting (a seqlock).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <mutex>

#include "bytewrist/base/time.hpp"
#include "bytewrist/loop/seqlock.hpp"

namespace bytewrist::loop {

struct Setpoint {
  std::array<double, 3> rpy{};  // roll, pitch, yaw (rad), already validated as finite by the writer
  MonotonicTime stamp{};        // time of arrival
  std::uint64_t sequence = 0;   // 0 = no setpoint yet; grows by one per write
  // The time-to-live: with no newer setpoint by stamp + ttl the wrist comes to rest. 0 = none
  // (the setpoint holds until the next).
  std::chrono::nanoseconds ttl{0};
};

class SetpointSlot {
 public:
  void write(const std::array<double, 3>& rpy, MonotonicTime stamp,
             std::chrono::nanoseconds ttl = std::chrono::nanoseconds{0}) {
    std::lock_guard<std::mutex> lock(writers_);
    ++written_;
    slot_.store(Setpoint{rpy, stamp, written_, ttl});
  }

  // How many setpoints were written so far (the sequence of the newest): writers only.
  std::uint64_t written() {
    std::lock_guard<std::mutex> lock(writers_);
    return written_;
  }

  // The loop's read: the newest consistent setpoint, or `previous` while a write is in progress.
  Setpoint read_or(const Setpoint& previous) const {
    Setpoint out = previous;
    return slot_.try_load(out) ? out : previous;
  }

 private:
  std::mutex writers_;
  std::uint64_t written_ = 0;
  Seqlock<Setpoint> slot_;
};

}  // namespace bytewrist::loop
