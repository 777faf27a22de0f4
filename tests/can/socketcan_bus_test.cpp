// What SocketCanBus does without a CAN bus: typed open errors and the RobStride filters. The rest
// of it runs on a real vcan bus (tests/system/test_emulator.py, through can_probe).
#include <gtest/gtest.h>

#include "bytewrist/can/socketcan_bus.hpp"

namespace bytewrist::can {
namespace {

SocketCanOptions on(const std::string& interface) {
  SocketCanOptions options;
  options.interface = interface;
  return options;
}

TEST(SocketCanBus, RefusesAnEmptyInterfaceName) {
  const auto bus = SocketCanBus::open(on(""));
  ASSERT_FALSE(bus.has_value());
  EXPECT_EQ(bus.error().kind, OpenError::Kind::bad_interface_name);
}

TEST(SocketCanBus, RefusesAnInterfaceNameLongerThanTheKernelAllows) {
  const auto bus = SocketCanBus::open(on("a-name-far-too-long-for-ifnamsiz"));
  ASSERT_FALSE(bus.has_value());
  EXPECT_EQ(bus.error().kind, OpenError::Kind::bad_interface_name);
}

TEST(SocketCanBus, NamesTheMissingKernelSupportOrTheMissingInterface) {
  // Without CAN in the kernel: no_can_support and a pointer to tools/vcan-run; with CAN: no such
  // interface. Either way a typed error, never a crash or a half-open bus.
  const auto bus = SocketCanBus::open(on("nocan9"));
  ASSERT_FALSE(bus.has_value());
  if (bus.error().kind == OpenError::Kind::no_can_support) {
    EXPECT_NE(bus.error().message.find("tools/vcan-run"), std::string::npos);
  } else {
    EXPECT_EQ(bus.error().kind, OpenError::Kind::no_such_interface);
    EXPECT_NE(bus.error().message.find("nocan9"), std::string::npos);
  }
}

TEST(RobstrideFilters, AcceptRepliesFromEachMotorToTheHostAndTheirTypeZeroAnswers) {
  const int motors[] = {1, 2};
  const auto filters = robstride_host_filters(0xFD, motors);
  ASSERT_EQ(filters.size(), 6u);
  EXPECT_EQ(filters[0].id, 0x01FDu);
  EXPECT_EQ(filters[1].id, 0x01FEu);
  EXPECT_EQ(filters[3].id, 0x02FDu);
  EXPECT_EQ(filters[4].id, 0x02FEu);
  for (const std::size_t i : {0u, 1u, 3u, 4u}) {
    EXPECT_EQ(filters[i].mask, 0xFFFFu);
    EXPECT_TRUE(filters[i].extended);
  }
}

TEST(RobstrideFilters, AcceptEachMotorsStatusFramesWhateverHostTheyAreAddressedTo) {
  const int motors[] = {1, 2};
  const auto filters = robstride_host_filters(0xFD, motors);
  ASSERT_EQ(filters.size(), 6u);
  EXPECT_EQ(filters[2].id, 0x02000100u);
  EXPECT_EQ(filters[5].id, 0x02000200u);
  for (const std::size_t i : {2u, 5u}) {
    EXPECT_EQ(filters[i].mask, 0x1F00FF00u);
    EXPECT_TRUE(filters[i].extended);
  }
}

// Commands to the wrist's motors from anyone (bits 7..0 name the motor): another controller.
TEST(RobstrideFilters, TheControllerAlsoSeesEveryFrameThatNamesOneOfItsMotors) {
  const int motors[] = {1, 2};
  const auto filters = robstride_controller_filters(0xFD, motors);
  ASSERT_EQ(filters.size(), 8u);
  EXPECT_EQ(filters[6].id, 0x01u);
  EXPECT_EQ(filters[7].id, 0x02u);
  for (std::size_t i = 6; i < 8; ++i) {
    EXPECT_EQ(filters[i].mask, 0xFFu);
    EXPECT_TRUE(filters[i].extended);
  }
}

TEST(RobstrideFilters, ForAScanAcceptEveryMotorByHostByte) {
  const auto filters = robstride_any_motor_filters(0xAA);
  ASSERT_EQ(filters.size(), 2u);
  EXPECT_EQ(filters[0].id, 0xAAu);
  EXPECT_EQ(filters[0].mask, 0xFFu);
  EXPECT_EQ(filters[1].id, 0xFEu);
}

}  // namespace
}  // namespace bytewrist::can
