// The emulated USB-CAN module's timing: the serial line at its baud, the CAN bus at its bit rate,
// USB delivery in 1 ms frames.
#include "bytewrist/emu/usb_module_link.hpp"

#include <gtest/gtest.h>

namespace bytewrist::emu {
namespace {

using std::chrono::microseconds;
using std::chrono::nanoseconds;

const MonotonicTime kEpoch{std::chrono::seconds(100)};

CanFrame eight_bytes() {
  CanFrame frame;
  frame.id = 0x0100FD01;
  frame.len = 8;
  return frame;
}

TEST(UsbModuleLink, ACommandReachesTheBusAfterItsSerialTimeAndItsCanTime) {
  UsbModuleLink link({}, kEpoch);
  const auto on_bus = link.to_bus(eight_bytes(), kEpoch);
  ASSERT_TRUE(on_bus.has_value());
  // 170 bit times at 921600 baud, then 131 bits and their stuffing at 1 Mbit/s.
  EXPECT_EQ(*on_bus - kEpoch, nanoseconds(170'000'000'000ULL / 921600 + 144'000));
}

TEST(UsbModuleLink, ACycleOfCommandsQueuesOnTheSerialLine) {
  UsbModuleLink link({}, kEpoch);
  const auto first = link.to_bus(eight_bytes(), kEpoch);
  const auto second = link.to_bus(eight_bytes(), kEpoch);
  const auto third = link.to_bus(eight_bytes(), kEpoch);
  EXPECT_EQ(*second - *first, nanoseconds(170'000'000'000ULL / 921600));
  EXPECT_EQ(*third - *second, *second - *first);
}

TEST(UsbModuleLink, AReplyReachesTheHostWithTheUsbFrameAfterTheOneItCompletedIn) {
  UsbModuleLink link({}, kEpoch);
  // On the bus and the serial line by 0.33 ms: the frame ending at 1 ms, read with the next.
  EXPECT_EQ(link.to_host(eight_bytes(), kEpoch) - kEpoch, std::chrono::milliseconds(2));
  UsbModuleLink late({}, kEpoch);
  EXPECT_EQ(late.to_host(eight_bytes(), kEpoch + microseconds(900)) - kEpoch,
            std::chrono::milliseconds(3));
}

TEST(UsbModuleLink, AModuleFedFasterThanItsCanBusDrainsDropsFrames) {
  UsbModuleTiming slow_bus;
  slow_bus.can_bitrate = 125000;  // a frame takes longer on the bus than on the serial line
  slow_bus.can_backlog = 4;
  UsbModuleLink link(slow_bus, kEpoch);
  int delivered = 0;
  for (int i = 0; i < 40; ++i) delivered += link.to_bus(eight_bytes(), kEpoch).has_value();
  EXPECT_LT(delivered, 40);
  EXPECT_EQ(link.dropped(), static_cast<std::uint64_t>(40 - delivered));
}

}  // namespace
}  // namespace bytewrist::emu
