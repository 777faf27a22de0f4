#include "bytewrist/can/fd_bus.hpp"
#include "bytewrist/rt/clock.hpp"

#include <linux/can.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

#include "error_frame.hpp"

namespace bytewrist::can {
namespace {

bool is_interface_gone(int error) {
  // ENETDOWN: link down; ENODEV/ENXIO: interface removed; EPIPE: the test double's peer closed.
  return error == ENETDOWN || error == ENODEV || error == ENXIO || error == EPIPE;
}

timespec to_timespec(MonotonicClock::duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace

FdCanBus::FdCanBus(int fd) : fd_(fd) {}

FdCanBus::FdCanBus(FdCanBus&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      state_(other.state_),
      counters_(other.counters_),
      last_errno_(other.last_errno_) {}

FdCanBus::~FdCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

void FdCanBus::mark_interface_down(int error) {
  last_errno_ = error;
  ++counters_.io_errors;
  state_ = BusState::interface_down;
}

void FdCanBus::recheck_link() {
  if (state_ == BusState::interface_down && link_is_up()) state_ = BusState::ok;
}

Status<SendError> FdCanBus::send(const CanFrame& frame) {
  can_frame raw{};
  raw.can_id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  raw.len = frame.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : frame.len;
  std::memcpy(raw.data, frame.data.data(), raw.len);
  const ssize_t n = ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    ++counters_.tx;
    if (state_ == BusState::interface_down) state_ = BusState::ok;
    return Ok{};
  }
  const int error = n < 0 ? errno : EIO;
  if (error == ENOBUFS || error == EAGAIN) {
    ++counters_.tx_dropped;
    return unexpected(SendError::queue_full);
  }
  if (is_interface_gone(error)) {
    mark_interface_down(error);
    return unexpected(SendError::interface_down);
  }
  last_errno_ = error;
  ++counters_.io_errors;
  return unexpected(SendError::io_error);
}

Expected<ReceivedFrame, ReceiveError> FdCanBus::receive(MonotonicTime deadline) {
  recheck_link();
  for (;;) {
    can_frame raw{};
    const ssize_t n = ::recv(fd_, &raw, sizeof raw, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      const MonotonicTime now = rt::now();
      std::array<std::uint8_t, 8> data{};
      std::memcpy(data.data(), raw.data, sizeof raw.data);
      if (raw.can_id & CAN_ERR_FLAG) {
        ++counters_.error_frames;
        state_ = apply_error_frame(state_, raw.can_id & CAN_ERR_MASK, data);
        continue;
      }
      if (raw.can_id & CAN_RTR_FLAG) continue;  // RobStride never uses remote frames
      ++counters_.rx;
      ReceivedFrame received;
      received.frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
      received.frame.id = raw.can_id & (received.frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      received.frame.len = raw.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : raw.len;
      received.frame.data = data;
      received.received_at = now;
      return received;
    }
    if (n == 0) {  // end of stream: only the socketpair double has one (its peer is gone)
      mark_interface_down(EPIPE);
      return unexpected(ReceiveError::interface_down);
    }
    if (n > 0) {  // a short record is not a CAN frame
      ++counters_.io_errors;
      continue;
    }
    const int error = errno;
    if (error == EINTR) continue;
    if (is_interface_gone(error)) {
      mark_interface_down(error);
      return unexpected(ReceiveError::interface_down);
    }
    if (error != EAGAIN) {
      last_errno_ = error;
      ++counters_.io_errors;
      return unexpected(ReceiveError::io_error);
    }
    const MonotonicTime now = rt::now();
    if (now >= deadline) {
      return unexpected(state_ == BusState::interface_down ? ReceiveError::interface_down
                                                           : ReceiveError::timed_out);
    }
    pollfd pfd{fd_, POLLIN, 0};
    const timespec timeout = to_timespec(deadline - now);
    if (::ppoll(&pfd, 1, &timeout, nullptr) < 0 && errno != EINTR) {
      last_errno_ = errno;
      ++counters_.io_errors;
      return unexpected(ReceiveError::io_error);
    }
  }
}

}  // namespace bytewrist::can
