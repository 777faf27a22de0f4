#include "bytewrist/robstride/interface_address.hpp"

#include <algorithm>
#include <charconv>

namespace bytewrist::robstride {

namespace {

bool blank_or_control(char c) {
  const auto u = static_cast<unsigned char>(c);
  return u <= 0x20 || u == 0x7F;
}

}  // namespace

std::string InterfaceAddressError::message() const {
  switch (kind) {
    case Kind::empty:
      return "is empty: give a SocketCAN interface (can0) or robstride-usb:DEVICE[@BAUD]";
    case Kind::name_too_long:
      return "'" + text + "' is not a SocketCAN interface name (1 to 15 characters)";
    case Kind::no_device:
      return "'" + text + "' names no device: robstride-usb:DEVICE[@BAUD], e.g. " +
             "robstride-usb:/dev/ttyUSB0";
    case Kind::bad_baud:
      return "'" + text + "' has no baud rate 1200..4000000 after '@' (the module runs at 921600)";
    case Kind::bad_character:  // not echoed: the text may hold a newline
      return "holds whitespace, a control character, or '/' or ':' in an interface name: give a "
             "SocketCAN interface (can0) or robstride-usb:DEVICE[@BAUD]";
  }
  return "'" + text + "' is not an interface";
}

Expected<InterfaceAddress, InterfaceAddressError> parse_interface_address(std::string_view text) {
  using Kind = InterfaceAddressError::Kind;
  const auto fail = [&](Kind kind) {
    return unexpected(InterfaceAddressError{kind, std::string(text)});
  };
  if (text.empty()) return fail(Kind::empty);
  if (std::any_of(text.begin(), text.end(), blank_or_control)) return fail(Kind::bad_character);
  if (!text.starts_with(kUsbModulePrefix)) {
    if (text.find_first_of("/:") != std::string_view::npos) return fail(Kind::bad_character);
    if (text.size() > 15) return fail(Kind::name_too_long);
    return InterfaceAddress{InterfaceAddress::Kind::socketcan, std::string(text), 0};
  }
  std::string_view device = text.substr(kUsbModulePrefix.size());
  std::uint32_t baud = kUsbModuleDefaultBaud;
  // The last '@' starts the baud: device paths may hold one, a baud never follows a '/'.
  if (const auto at = device.rfind('@');
      at != std::string_view::npos && device.find('/', at) == std::string_view::npos) {
    const std::string_view digits = device.substr(at + 1);
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), baud);
    if (digits.empty() || error != std::errc{} || end != digits.data() + digits.size() ||
        baud < 1200 || baud > 4000000) {
      return fail(Kind::bad_baud);
    }
    device = device.substr(0, at);
  }
  if (device.empty()) return fail(Kind::no_device);
  return InterfaceAddress{InterfaceAddress::Kind::usb_module, std::string(device), baud};
}

}  // namespace bytewrist::robstride
