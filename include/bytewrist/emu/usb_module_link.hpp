// The maker's USB-CAN module between a host and the CAN bus, as timing: when a frame the host
// wrote reaches the bus, and when a frame from the bus reaches the host. Pure: the caller owns the
// clock and the serial device.
//   host -> bus: the serial line carries the packets one after another at the baud (10 bit times
//     a byte), then the module puts each frame on the CAN bus at its bit rate, in order; a module
//     whose CAN backlog is full drops the frame (it does no pacing).
//   bus -> host: the frame on the bus, its packet on the serial line, then the CH340's USB
//     delivery: a full-speed device is read once per 1 ms USB frame, and the bytes of a frame
//     reach the host with the read of the frame after the one they completed in (1 to 2 ms).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/base/time.hpp"

namespace bytewrist::emu {

struct UsbModuleTiming {
  std::uint32_t baud = 921600;
  std::uint32_t can_bitrate = 1000000;
  std::chrono::nanoseconds usb_frame{std::chrono::milliseconds(1)};
  int can_backlog = 16;  // frames the module holds for the CAN bus
};

class UsbModuleLink {
 public:
  UsbModuleLink(const UsbModuleTiming& timing, MonotonicTime epoch);

  // The host's packet of `frame` arrived at `now`: when the frame is on the bus (its last bit),
  // or empty when the module dropped it.
  std::optional<MonotonicTime> to_bus(const CanFrame& frame, MonotonicTime now);
  // A motor starts sending `frame` at `at`: when the host can read its packet.
  MonotonicTime to_host(const CanFrame& frame, MonotonicTime at);

  std::uint64_t dropped() const { return dropped_; }
  const UsbModuleTiming& timing() const { return timing_; }

 private:
  std::chrono::nanoseconds serial_time(const CanFrame& frame) const;
  std::chrono::nanoseconds can_time(const CanFrame& frame) const;

  UsbModuleTiming timing_;
  MonotonicTime epoch_;          // a USB frame boundary
  MonotonicTime line_out_free_;  // host -> module serial line
  MonotonicTime line_in_free_;   // module -> host serial line
  MonotonicTime can_free_;       // the CAN bus (both directions share it)
  std::uint64_t dropped_ = 0;
};

}  // namespace bytewrist::emu
