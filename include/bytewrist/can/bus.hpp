// The CAN bus as the controller, the emulator and the tools see it: send one frame without
// blocking, receive with an absolute monotonic deadline, a pollable fd, the bus state learnt from
// error frames, and counters. Implementations: SocketCanBus (socketcan_bus.hpp) and, for unit
// tests, SocketPairBus (socketpair_bus.hpp); both share the same non-blocking read/write/poll code
// (FdCanBus).
//
// Real-time contract: send(), receive() and the batch calls allocate nothing and never block
// beyond the deadline given (sends never block: a full transmit queue is reported as
// SendError::queue_full and counted). The batch calls are what a control cycle uses: all of a
// cycle's frames in one system call out, everything that arrived in one system call in (the
// FdCanBus implementation: sendmmsg and recvmmsg).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/time.hpp"

namespace bytewrist::can {

// What the error frames (and the interface flags) say about the bus. Ordered by severity from
// error_warning on; `restarted` means the controller came back from bus-off and is error-active
// again.
enum class BusState : std::uint8_t {
  ok,
  error_warning,
  error_passive,
  bus_off,
  restarted,
  interface_down,
};
// The one name of each state, in logs and the status JSON alike: "active" (ok), "warning",
// "passive", "bus_off", "restarted", "down" (interface_down).
std::string_view to_string(BusState state);

enum class SendError : std::uint8_t {
  queue_full,      // ENOBUFS / EAGAIN: the transmit queue is full; the frame was dropped
  interface_down,  // ENETDOWN / ENXIO: the interface is down or gone
  io_error,        // anything else (see FdCanBus::last_errno())
};
std::string_view to_string(SendError error);

enum class ReceiveError : std::uint8_t {
  timed_out,       // no data frame before the deadline (error frames are consumed, not returned)
  interface_down,  // ENETDOWN: the interface went down
  io_error,
};
std::string_view to_string(ReceiveError error);

struct ReceivedFrame {
  CanFrame frame;
  MonotonicTime received_at;  // CLOCK_MONOTONIC read right after the frame left the socket
};

struct BusCounters {
  std::uint64_t tx = 0;            // frames handed to the kernel
  std::uint64_t rx = 0;            // data frames received
  std::uint64_t tx_dropped = 0;    // frames refused because the transmit queue was full
  std::uint64_t error_frames = 0;  // error frames received
  std::uint64_t io_errors = 0;  // failed reads/writes other than queue-full (incl. interface down)
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  // Hands one frame to the transmit queue; never blocks.
  virtual Status<SendError> send(const CanFrame& frame) = 0;
  // The next data frame, waiting at most until `deadline` (a deadline in the past polls once).
  virtual Expected<ReceivedFrame, ReceiveError> receive(MonotonicTime deadline) = 0;
  // Hands `frames` to the transmit queue in order, never blocking; the number handed over (the
  // rest were dropped: counted in tx_dropped, and state() tells an interface that went down), or
  // an error when none was.
  virtual Expected<std::size_t, SendError> send_batch(std::span<const CanFrame> frames) {
    std::size_t sent = 0;
    for (const CanFrame& frame : frames) {
      auto status = send(frame);
      if (!status) {
        if (sent == 0) return unexpected(status.error());
        break;  // as sendmmsg: the frames after the first failure are not sent
      }
      ++sent;
    }
    return sent;
  }
  // The data frames already received, without waiting, up to out.size() (error frames are
  // consumed into state()); 0 when none is pending. last_batch_full() then says whether the read
  // took as many records as it could, so that more may be waiting.
  virtual Expected<std::size_t, ReceiveError> receive_batch(std::span<CanFrame> out) {
    std::size_t got = 0;
    while (got < out.size()) {
      auto received = receive(MonotonicTime{});
      if (!received) {
        if (received.error() == ReceiveError::timed_out || got > 0) break;
        return unexpected(received.error());
      }
      out[got++] = received->frame;
    }
    return got;
  }
  virtual bool last_batch_full() const { return false; }
  // From now on, frames another socket of this computer sent are marked from_this_host, and
  // error frames among them are dropped (they cannot be the bus's). A bus with no local senders
  // (the USB-CAN module) has nothing to mark.
  virtual void distrust_local_frames() {}
  // Readable when a frame (data or error) or an error condition is pending; for poll/epoll loops.
  virtual int fd() const = 0;

  virtual BusState state() const = 0;
  virtual const BusCounters& counters() const = 0;
};

}  // namespace bytewrist::can
