// The interface syntax: a SocketCAN name, or the maker's USB-CAN module on a serial device.
#include "bytewrist/robstride/interface_address.hpp"

#include <gtest/gtest.h>

namespace bytewrist::robstride {
namespace {

using Kind = InterfaceAddress::Kind;
using ErrorKind = InterfaceAddressError::Kind;

TEST(InterfaceAddress, APlainNameIsASocketCanInterface) {
  const auto address = parse_interface_address("can0");
  ASSERT_TRUE(address.has_value());
  EXPECT_EQ(address->kind, Kind::socketcan);
  EXPECT_EQ(address->name, "can0");
}

TEST(InterfaceAddress, TheModuleRunsAt921600BaudUnlessGiven) {
  const auto address = parse_interface_address("robstride-usb:/dev/ttyUSB0");
  ASSERT_TRUE(address.has_value());
  EXPECT_EQ(address->kind, Kind::usb_module);
  EXPECT_EQ(address->name, "/dev/ttyUSB0");
  EXPECT_EQ(address->baud, 921600u);
}

TEST(InterfaceAddress, TheBaudFollowsTheLastAt) {
  const auto address = parse_interface_address("robstride-usb:/dev/serial/by-id/usb-1a86@x@115200");
  ASSERT_TRUE(address.has_value());
  EXPECT_EQ(address->name, "/dev/serial/by-id/usb-1a86@x");
  EXPECT_EQ(address->baud, 115200u);
}

TEST(InterfaceAddress, AnAtInsideTheDevicePathIsNoBaud) {
  const auto address = parse_interface_address("robstride-usb:/tmp/a@b/tty");
  ASSERT_TRUE(address.has_value());
  EXPECT_EQ(address->name, "/tmp/a@b/tty");
  EXPECT_EQ(address->baud, 921600u);
}

// A newline in the interface went into the service's notify status as a line of its own.
TEST(InterfaceAddress, RefusesWhitespaceControlCharactersAndPathSeparatorsInANameOrDevice) {
  for (const char* text : {"can0\nSTATUS=ready", "can 0", "can\t0", "can/0", "can:0", "can\x7f",
                           "robstride-usb:/dev/ttyUSB0\nX", "robstride-usb:/dev/tty USB0"}) {
    const auto address = parse_interface_address(text);
    ASSERT_FALSE(address.has_value()) << text;
    EXPECT_EQ(address.error().kind, ErrorKind::bad_character) << text;
    EXPECT_EQ(address.error().message().find('\n'), std::string::npos) << text;
  }
}

TEST(InterfaceAddress, RefusalsSayWhatIsWrong) {
  EXPECT_EQ(parse_interface_address("").error().kind, ErrorKind::empty);
  EXPECT_EQ(parse_interface_address("a_name_of_16_chr").error().kind, ErrorKind::name_too_long);
  EXPECT_EQ(parse_interface_address("robstride-usb:").error().kind, ErrorKind::no_device);
  EXPECT_EQ(parse_interface_address("robstride-usb:@921600").error().kind, ErrorKind::no_device);
  for (const char* baud : {"/dev/ttyUSB0@", "/dev/ttyUSB0@fast", "/dev/ttyUSB0@9600x",
                           "/dev/ttyUSB0@300", "/dev/ttyUSB0@99999999999"}) {
    const auto address = parse_interface_address(std::string("robstride-usb:") + baud);
    ASSERT_FALSE(address.has_value()) << baud;
    EXPECT_EQ(address.error().kind, ErrorKind::bad_baud) << baud;
    EXPECT_NE(address.error().message().find("robstride-usb:"), std::string::npos);
  }
}

}  // namespace
}  // namespace bytewrist::robstride
