// What an interface string (config can.interface, every --iface) names: `NAME`, a SocketCAN
// interface, or `robstride-usb:DEVICE[@BAUD]`, the maker's USB-CAN module on a serial device
// (921600 baud unless given). Pure: the config's validation and the bus factory read it alike.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::robstride {

inline constexpr std::string_view kUsbModulePrefix = "robstride-usb:";
inline constexpr std::uint32_t kUsbModuleDefaultBaud = 921600;

struct InterfaceAddress {
  enum class Kind { socketcan, usb_module };
  Kind kind = Kind::socketcan;
  std::string name;        // the SocketCAN interface, or the module's serial device
  std::uint32_t baud = 0;  // usb_module only
};

struct InterfaceAddressError {
  enum class Kind {
    empty,
    name_too_long,  // a SocketCAN name beyond IFNAMSIZ - 1 = 15 characters
    no_device,      // robstride-usb: without a device path
    bad_baud,       // @BAUD not a whole number 1200..4000000
    // a control character or whitespace anywhere, or '/' or ':' in a SocketCAN name (the
    // kernel's own rule): such a string would also break the lines it is logged and reported in
    bad_character,
  };
  Kind kind = Kind::empty;
  std::string text;  // the offending string
  std::string message() const;
};

Expected<InterfaceAddress, InterfaceAddressError> parse_interface_address(std::string_view text);

}  // namespace bytewrist::robstride
