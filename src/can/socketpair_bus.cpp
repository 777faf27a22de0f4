#include "bytewrist/can/socketpair_bus.hpp"
#include "bytewrist/rt/clock.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace bytewrist::can {

bool SocketPairBus::link_is_up() const {
  pollfd pfd{fd(), 0, 0};
  return ::poll(&pfd, 1, 0) >= 0 && (pfd.revents & (POLLHUP | POLLERR)) == 0;
}

SocketPairPeer::~SocketPairPeer() {
  disconnect();
}

void SocketPairPeer::disconnect() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SocketPairPeer::write_raw(std::uint32_t can_id, std::uint8_t len,
                               const std::array<std::uint8_t, 8>& data) {
  can_frame raw{};
  raw.can_id = can_id;
  raw.len = len;
  std::memcpy(raw.data, data.data(), sizeof raw.data);
  return ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT | MSG_NOSIGNAL) ==
         static_cast<ssize_t>(sizeof raw);
}

bool SocketPairPeer::inject(const CanFrame& frame) {
  const canid_t id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  return write_raw(id, frame.len, frame.data);
}

bool SocketPairPeer::inject_error(std::uint32_t error_class,
                                  const std::array<std::uint8_t, 8>& data) {
  return write_raw(CAN_ERR_FLAG | (error_class & CAN_ERR_MASK), CAN_ERR_DLC, data);
}

std::optional<CanFrame> SocketPairPeer::next_sent(MonotonicTime deadline) {
  for (;;) {
    can_frame raw{};
    if (::recv(fd_, &raw, sizeof raw, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof raw)) {
      CanFrame frame;
      frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
      frame.id = raw.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      frame.len = raw.len;
      std::memcpy(frame.data.data(), raw.data, sizeof raw.data);
      return frame;
    }
    const auto now = rt::now();
    if (errno != EAGAIN || now >= deadline) return std::nullopt;
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(deadline - now).count();
    pollfd pfd{fd_, POLLIN, 0};
    ::poll(&pfd, 1, static_cast<int>(ms));
  }
}

Expected<SocketPair, int> SocketPair::create(int send_buffer) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds) < 0) {
    return unexpected(errno);
  }
  if (send_buffer > 0 &&
      ::setsockopt(fds[0], SOL_SOCKET, SO_SNDBUF, &send_buffer, sizeof send_buffer) < 0) {
    const int error = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    return unexpected(error);
  }
  return SocketPair{SocketPairBus(fds[0]), SocketPairPeer(fds[1])};
}

}  // namespace bytewrist::can
