// The emulated drives on the bus, as a loop of turns. Hardware drives answer each command a reply
// time after it arrived; here the kernel stamps each frame's arrival, so no clock read is needed
// to know it. When frames come, the loop first lets the cycle's frames gather for a reply time (a
// controller's three frames arrive one by one: its batched send yields to this higher-priority
// process after each), then reads them all, and sends every reply due by then in one batch. A cycle
// of three frames costs four system calls: ppoll, clock_nanosleep (the gather), recvmmsg, sendmmsg.
// A reply due later (an enable's Run status, an injected delay) is waited for with an absolute
// sleep when it is near, else by the ppoll.
#pragma once

#include <signal.h>

#include <cstdint>
#include <functional>
#include <string>

#include "bytewrist/base/time.hpp"
#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/emu/emulator.hpp"

namespace bytewrist::emu_program {

// The loop's own system calls, counted where they are made.
struct DriveLoopCalls {
  std::uint64_t ppoll = 0, recvmmsg = 0, clock_gettime = 0, clock_nanosleep = 0, sendmmsg = 0;
  std::uint64_t frames = 0;  // received
  std::uint64_t total() const {
    return ppoll + recvmmsg + clock_gettime + clock_nanosleep + sendmmsg;
  }
  // "N frames in; system calls: … = X per three frames"
  std::string describe() const;
};

class DriveLoop {
 public:
  // `control_fd`: the fault-injection FIFO (-1: none); `on_control` reads it when readable.
  // `after_turn` runs after every turn (logging of changes). `wait_mask`: the signal mask inside
  // the wait, in which SIGTERM/SIGINT are deliverable.
  DriveLoop(emu::Emulator& emulator, can::SocketCanBus& bus, int control_fd,
            std::function<void(MonotonicTime)> on_control, std::function<void()> after_turn,
            const sigset_t& wait_mask, MonotonicTime start);

  // Turns until `stop` is set (by a signal handler). When `report` is set, logs the system calls
  // since the last report (one line, "drive loop: …") and clears it.
  void run(const volatile sig_atomic_t& stop, volatile sig_atomic_t& report);
  const DriveLoopCalls& calls() const { return calls_; }

 private:
  void wait_and_read(const volatile sig_atomic_t& stop);
  void send_due(MonotonicTime now);

  emu::Emulator& emulator_;
  can::SocketCanBus& bus_;
  int control_fd_;
  std::function<void(MonotonicTime)> on_control_;
  std::function<void()> after_turn_;
  sigset_t wait_mask_;
  MonotonicTime now_;  // the latest time known without reading the clock (a lower bound)
  bool more_pending_ = false;
  DriveLoopCalls calls_;
  DriveLoopCalls reported_;  // the counts at the last report
};

}  // namespace bytewrist::emu_program
