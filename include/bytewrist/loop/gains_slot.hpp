// Gains changed at run time, from the socket thread to the real-time loop: each motor's newest kp
// and kd. Writers (never the loop) serialise among themselves on a mutex the loop never takes and
// store the whole table, so a change to one motor never hides another's; the loop reads it without
// waiting (a seqlock) and applies at its next cycle what changed since the table it applied last.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>

#include "bytewrist/loop/seqlock.hpp"

namespace bytewrist::loop {

struct MotorGains {
  double kp = 0, kd = 0;
  std::uint64_t sequence = 0;  // the change that set them; 0 = never changed (the config's)
};

struct GainsTable {
  std::array<MotorGains, 3> motors{};
  std::uint64_t sequence = 0;  // the newest change in it
};

class GainsSlot {
 public:
  // Writers: motor 0..2 gets kp and kd (validated by the caller); returns this change's sequence.
  std::uint64_t write(int motor, double kp, double kd) {
    std::lock_guard<std::mutex> lock(writers_);
    table_.sequence += 1;
    table_.motors[static_cast<std::size_t>(motor)] = {kp, kd, table_.sequence};
    slot_.store(table_);
    return table_.sequence;
  }

  // The loop's read: false while a write is in progress (the loop tries again next cycle).
  bool read(GainsTable& out) const { return slot_.try_load(out); }

 private:
  std::mutex writers_;
  GainsTable table_;  // guarded by writers_
  Seqlock<GainsTable> slot_;
};

}  // namespace bytewrist::loop
