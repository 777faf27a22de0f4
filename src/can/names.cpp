// Names of the bus states and errors, for logs, status JSON and messages.
#include "bytewrist/can/bus.hpp"

namespace bytewrist::can {

std::string_view to_string(BusState state) {
  switch (state) {
    case BusState::ok:
      return "active";
    case BusState::error_warning:
      return "warning";
    case BusState::error_passive:
      return "passive";
    case BusState::bus_off:
      return "bus_off";
    case BusState::restarted:
      return "restarted";
    case BusState::interface_down:
      return "down";
  }
  return "unknown";
}

std::string_view to_string(SendError error) {
  switch (error) {
    case SendError::queue_full:
      return "transmit queue full";
    case SendError::interface_down:
      return "interface down";
    case SendError::io_error:
      return "I/O error";
  }
  return "unknown";
}

std::string_view to_string(ReceiveError error) {
  switch (error) {
    case ReceiveError::timed_out:
      return "timed out";
    case ReceiveError::interface_down:
      return "interface down";
    case ReceiveError::io_error:
      return "I/O error";
  }
  return "unknown";
}

}  // namespace bytewrist::can
