// Error frames built by hand per linux/can/error.h, decoded into bus state.
#include <gtest/gtest.h>
#include <linux/can/error.h>

#include "error_frame.hpp"

namespace bytewrist::can {
namespace {

std::array<std::uint8_t, 8> controller(std::uint8_t status) {
  return {0, status, 0, 0, 0, 0, 0, 0};
}

TEST(ErrorFrame, BusOffGivesBusOff) {
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_BUSOFF, {}), BusState::bus_off);
}

TEST(ErrorFrame, RestartedGivesRestarted) {
  EXPECT_EQ(apply_error_frame(BusState::bus_off, CAN_ERR_RESTARTED, {}), BusState::restarted);
}

TEST(ErrorFrame, ControllerTxPassiveGivesErrorPassive) {
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_CRTL, controller(CAN_ERR_CRTL_TX_PASSIVE)),
            BusState::error_passive);
}

TEST(ErrorFrame, ControllerRxPassiveGivesErrorPassive) {
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_CRTL, controller(CAN_ERR_CRTL_RX_PASSIVE)),
            BusState::error_passive);
}

TEST(ErrorFrame, ControllerWarningGivesErrorWarning) {
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_CRTL, controller(CAN_ERR_CRTL_RX_WARNING)),
            BusState::error_warning);
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_CRTL, controller(CAN_ERR_CRTL_TX_WARNING)),
            BusState::error_warning);
}

TEST(ErrorFrame, PassiveOutranksWarningInOneFrame) {
  const auto both = controller(CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_TX_PASSIVE);
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_CRTL, both), BusState::error_passive);
}

TEST(ErrorFrame, BusOffOutranksAControllerStatusInOneFrame) {
  EXPECT_EQ(apply_error_frame(BusState::ok, CAN_ERR_BUSOFF | CAN_ERR_CRTL,
                              controller(CAN_ERR_CRTL_TX_WARNING)),
            BusState::bus_off);
}

TEST(ErrorFrame, ControllerBackToErrorActiveGivesOk) {
  EXPECT_EQ(
      apply_error_frame(BusState::error_passive, CAN_ERR_CRTL, controller(CAN_ERR_CRTL_ACTIVE)),
      BusState::ok);
}

TEST(ErrorFrame, ABufferOverflowLeavesTheStateAlone) {
  EXPECT_EQ(apply_error_frame(BusState::error_warning, CAN_ERR_CRTL,
                              controller(CAN_ERR_CRTL_RX_OVERFLOW)),
            BusState::error_warning);
}

TEST(ErrorFrame, AProtocolViolationLeavesTheStateAlone) {
  EXPECT_EQ(apply_error_frame(BusState::error_passive, CAN_ERR_PROT, {0, 0, CAN_ERR_PROT_BIT}),
            BusState::error_passive);
}

}  // namespace
}  // namespace bytewrist::can
