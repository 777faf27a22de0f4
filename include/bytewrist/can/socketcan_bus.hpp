// SocketCAN: a non-blocking CAN_RAW socket on one interface (can0, vcan0, ...), with kernel receive
// filters, error frames subscribed (CAN_RAW_ERR_FILTER) and turned into bus state, and interface
// down/up detection (ENETDOWN from the socket; the interface flags while down).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bytewrist/can/fd_bus.hpp"

namespace bytewrist::can {

// Accept a frame when (frame.id & mask) == (id & mask) and its format (extended or standard)
// matches.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;
};

// The error classes subscribed by default (linux/can/error.h): controller state (warning/passive/
// active), bus-off, restarted, transmit timeout, protocol violations and transceiver faults. ACK,
// arbitration-lost and generic bus errors are left out: on a bus with no other node they flood.
std::uint32_t default_error_mask();

struct SocketCanOptions {
  std::string interface = "vcan0";
  std::vector<CanFilter> filters;  // empty = receive every data frame
  std::uint32_t error_mask = default_error_mask();
};

struct OpenError {
  enum class Kind {
    no_can_support,     // EAFNOSUPPORT: the kernel has no CAN
    no_such_interface,  // ENODEV: no interface of that name
    bad_interface_name,
    permission_denied,
    system_error,
  };
  Kind kind = Kind::system_error;
  int sys_errno = 0;
  std::string message;  // complete, for the user
};

class SocketCanBus final : public FdCanBus {
 public:
  static Expected<SocketCanBus, OpenError> open(const SocketCanOptions& options);
  SocketCanBus(SocketCanBus&&) noexcept = default;

  const char* interface() const { return interface_.data(); }
  // Replaces the receive filters (empty: every data frame); errno on failure.
  Status<int> set_filters(std::span<const CanFilter> filters);
  // Whether the interface is up (IFF_UP): start-up waits for it, the bus recovers by it.
  bool link_is_up() const override;

 private:
  SocketCanBus(int fd, const std::string& interface);
  std::array<char, 16> interface_{};  // IFNAMSIZ
};

// Filters for a host talking to RobStride motors: replies carry the motor ID in bits 15..8 and the
// host ID in bits 7..0 (type 0 replies carry 0xFE there instead of the host ID); a motor's type-2
// status frames whatever their host byte (a drive answers a type-1 command, which names no host,
// to the last host that named itself: another host's parameter read diverts them).
std::vector<CanFilter> robstride_host_filters(int host_id, std::span<const int> motor_ids);
// The controller's filters: the host's, and every frame that names one of its motors in bits 7..0
// (commands to them, whoever sends them: another controller on the bus).
std::vector<CanFilter> robstride_controller_filters(int host_id, std::span<const int> motor_ids);
// Filters for a host that wants every reply to it, from any motor (scan).
std::vector<CanFilter> robstride_any_motor_filters(int host_id);

}  // namespace bytewrist::can
