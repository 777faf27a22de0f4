// Decoding of SocketCAN error frames (linux/can/error.h) into bus state. Pure: no I/O.
#pragma once

#include <array>
#include <cstdint>

#include "bytewrist/can/bus.hpp"

namespace bytewrist::can {

// The state after an error frame with identifier `can_id` (CAN_ERR_FLAG and class bits) and payload
// `data` arrives in state `current`. Classes that say nothing about the controller state (protocol
// violations, transceiver, transmit timeout, lost arbitration) leave it unchanged.
BusState apply_error_frame(BusState current, std::uint32_t can_id,
                           const std::array<std::uint8_t, 8>& data);

}  // namespace bytewrist::can
