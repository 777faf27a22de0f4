// The unit-test double of the CAN bus: a SOCK_SEQPACKET socketpair carrying Linux `struct
// can_frame` records. SocketPairBus is the bus under test and runs the very same FdCanBus code as
// SocketCanBus; SocketPairPeer is the test's end of the wire: it injects data and error frames,
// reads what was sent, and can vanish (the bus then reports the interface down).
#pragma once

#include <cstdint>
#include <optional>
#include <utility>

#include "bytewrist/can/fd_bus.hpp"

namespace bytewrist::can {

class SocketPairBus final : public FdCanBus {
 public:
  SocketPairBus(SocketPairBus&&) noexcept = default;

 protected:
  bool link_is_up() const override;

 private:
  friend struct SocketPair;
  explicit SocketPairBus(int fd) : FdCanBus(fd) {}
};

class SocketPairPeer {
 public:
  SocketPairPeer(SocketPairPeer&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  SocketPairPeer& operator=(SocketPairPeer&&) = delete;
  ~SocketPairPeer();

  bool inject(const CanFrame& frame);
  // An error frame as the kernel delivers it: CAN_ERR_FLAG | class bits, 8 data bytes.
  bool inject_error(std::uint32_t error_class, const std::array<std::uint8_t, 8>& data);
  // The next frame the bus sent, waiting until the deadline.
  std::optional<CanFrame> next_sent(MonotonicTime deadline);
  // Closes this end: the bus sees its link gone.
  void disconnect();

 private:
  friend struct SocketPair;
  explicit SocketPairPeer(int fd) : fd_(fd) {}
  bool write_raw(std::uint32_t can_id, std::uint8_t len, const std::array<std::uint8_t, 8>& data);
  int fd_ = -1;
};

struct SocketPair {
  SocketPairBus bus;
  SocketPairPeer peer;
  // send_buffer > 0 shrinks the bus's send buffer so a test can fill it (queue-full path).
  static Expected<SocketPair, int> create(int send_buffer = 0);
};

}  // namespace bytewrist::can
