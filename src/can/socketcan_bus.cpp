#include "bytewrist/can/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace bytewrist::can {
namespace {

Unexpected<OpenError> open_error(OpenError::Kind kind, int error, std::string message) {
  return unexpected(OpenError{kind, error, std::move(message)});
}

std::string errno_text(int error) {
  return std::strerror(error);
}

}  // namespace

std::uint32_t default_error_mask() {
  return CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_BUSOFF |
         CAN_ERR_RESTARTED;
}

SocketCanBus::SocketCanBus(int fd, const std::string& interface) : FdCanBus(fd) {
  std::memcpy(interface_.data(), interface.data(), interface.size());
}

Expected<SocketCanBus, OpenError> SocketCanBus::open(const SocketCanOptions& options) {
  const std::string& name = options.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    return open_error(OpenError::Kind::bad_interface_name, EINVAL,
                      "'" + name + "' is not a network interface name");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int error = errno;
    if (error == EAFNOSUPPORT) {
      return open_error(OpenError::Kind::no_can_support, error,
                        "this kernel has no CAN support (socket(PF_CAN) failed: " +
                            errno_text(error) + ") — use tools/vcan-run");
    }
    return open_error(error == EPERM || error == EACCES ? OpenError::Kind::permission_denied
                                                        : OpenError::Kind::system_error,
                      error, "cannot open a CAN socket: " + errno_text(error));
  }
  SocketCanBus bus(fd, name);  // owns fd from here on

  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) {
    return open_error(OpenError::Kind::no_such_interface, ENODEV,
                      "no CAN interface '" + name + "' (create it, e.g. `ip link add dev " + name +
                          " type vcan`, or run under tools/vcan-run)");
  }

  if (!options.filters.empty()) {
    if (auto set = bus.set_filters(options.filters); !set) {
      return open_error(OpenError::Kind::system_error, set.error(),
                        "cannot set CAN receive filters: " + errno_text(set.error()));
    }
  }
  const can_err_mask_t error_mask = options.error_mask & CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask) < 0) {
    const int error = errno;
    return open_error(OpenError::Kind::system_error, error,
                      "cannot subscribe to CAN error frames: " + errno_text(error));
  }

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) < 0) {
    const int error = errno;
    return open_error(
        error == ENODEV ? OpenError::Kind::no_such_interface : OpenError::Kind::system_error, error,
        "cannot bind to CAN interface '" + name + "': " + errno_text(error));
  }
  return bus;
}

Status<int> SocketCanBus::set_filters(std::span<const CanFilter> wanted) {
  std::vector<can_filter> filters;
  filters.reserve(wanted.size());
  for (const CanFilter& f : wanted) {
    const canid_t format = f.extended ? CAN_EFF_FLAG : 0;
    const canid_t id_mask = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    filters.push_back(
        can_filter{(f.id & id_mask) | format, (f.mask & id_mask) | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  // No filter at all is the kernel's "receive every frame" default (the one filter 0/0).
  if (filters.empty()) filters.push_back(can_filter{0, 0});
  if (::setsockopt(fd(), SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
    return unexpected(errno);
  }
  return Ok{};
}

bool SocketCanBus::link_is_up() const {
  ifreq request{};
  std::memcpy(request.ifr_name, interface_.data(), interface_.size());
  if (::ioctl(fd(), SIOCGIFFLAGS, &request) < 0) return false;
  return (request.ifr_flags & IFF_UP) != 0;
}

namespace {
// A type-2 status frame from a motor, whichever host it is addressed to (bits 28..24 the type).
constexpr std::uint32_t kStatusType = 0x02u << 24;
constexpr std::uint32_t kTypeAndMotor = 0x1F00FF00u;
}  // namespace

std::vector<CanFilter> robstride_host_filters(int host_id, std::span<const int> motor_ids) {
  std::vector<CanFilter> filters;
  for (const int motor : motor_ids) {
    const auto base = static_cast<std::uint32_t>(motor & 0xFF) << 8;
    filters.push_back({base | static_cast<std::uint32_t>(host_id & 0xFF), 0xFFFF, true});
    filters.push_back({base | 0xFEu, 0xFFFF, true});
    filters.push_back({kStatusType | base, kTypeAndMotor, true});  // status to any host
  }
  return filters;
}

std::vector<CanFilter> robstride_controller_filters(int host_id, std::span<const int> motor_ids) {
  std::vector<CanFilter> filters = robstride_host_filters(host_id, motor_ids);
  for (const int motor : motor_ids) {
    filters.push_back({static_cast<std::uint32_t>(motor & 0xFF), 0xFF, true});
  }
  return filters;
}

std::vector<CanFilter> robstride_any_motor_filters(int host_id) {
  return {{static_cast<std::uint32_t>(host_id & 0xFF), 0xFF, true}, {0xFEu, 0xFF, true}};
}

}  // namespace bytewrist::can
