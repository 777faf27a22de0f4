// The bus an interface string names (config can.interface, every --iface): `NAME`, a SocketCAN
// interface, or `robstride-usb:DEVICE[@BAUD]`, the maker's USB-CAN module. The daemon, the bus
// verbs and the emulator's tests all open their bus here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bytewrist/can/bus.hpp"
#include "bytewrist/can/socketcan_bus.hpp"

namespace bytewrist::can {

// `filters`: the frames to receive (empty: all), in the kernel for SocketCAN, in the bus for the
// module.
Expected<std::unique_ptr<CanBus>, OpenError> open_bus(const std::string& interface,
                                                      std::vector<CanFilter> filters);

// Whether an opened bus can carry frames now: a SocketCAN interface that is up, a module whose
// device is there.
bool link_is_up(const CanBus& bus);

}  // namespace bytewrist::can
