#include "error_frame.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace bytewrist::can {

BusState apply_error_frame(BusState current, std::uint32_t can_id,
                           const std::array<std::uint8_t, 8>& data) {
  // One frame can carry several classes; the most severe one decides.
  if (can_id & CAN_ERR_BUSOFF) return BusState::bus_off;
  if (can_id & CAN_ERR_RESTARTED) return BusState::restarted;
  if (can_id & CAN_ERR_CRTL) {
    const std::uint8_t crtl = data[1];
    if (crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) return BusState::error_passive;
    if (crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) return BusState::error_warning;
    if (crtl & CAN_ERR_CRTL_ACTIVE) return BusState::ok;
  }
  return current;
}

}  // namespace bytewrist::can
