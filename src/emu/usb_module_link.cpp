#include "bytewrist/emu/usb_module_link.hpp"

#include <algorithm>

#include "bytewrist/robstride/at_packet.hpp"

namespace bytewrist::emu {
namespace {

std::chrono::nanoseconds bit_times(std::uint64_t bits, std::uint32_t rate) {
  return std::chrono::nanoseconds(bits * 1'000'000'000ULL / rate);
}

}  // namespace

UsbModuleLink::UsbModuleLink(const UsbModuleTiming& timing, MonotonicTime epoch)
    : timing_(timing),
      epoch_(epoch),
      line_out_free_(epoch),
      line_in_free_(epoch),
      can_free_(epoch) {}

std::chrono::nanoseconds UsbModuleLink::serial_time(const CanFrame& frame) const {
  return bit_times(10 * robstride::at::packet_size(frame.len), timing_.baud);
}

// A data frame's bits without stuffing (SOF, ID, control, data, CRC, ACK, EOF) and the
// 3-bit intermission, plus the stuff bits of a typical frame (one in ten).
std::chrono::nanoseconds UsbModuleLink::can_time(const CanFrame& frame) const {
  const std::uint64_t bits = (frame.extended ? 67 : 47) + 8 * std::uint64_t{frame.len};
  return bit_times(bits + bits / 10, timing_.can_bitrate);
}

std::optional<MonotonicTime> UsbModuleLink::to_bus(const CanFrame& frame, MonotonicTime now) {
  line_out_free_ = std::max(line_out_free_, now) + serial_time(frame);
  const MonotonicTime received = line_out_free_;
  const MonotonicTime start = std::max(received, can_free_);
  if (start - received > timing_.can_backlog * can_time(frame)) {
    ++dropped_;
    return std::nullopt;
  }
  can_free_ = start + can_time(frame);
  return can_free_;
}

MonotonicTime UsbModuleLink::to_host(const CanFrame& frame, MonotonicTime at) {
  can_free_ = std::max(can_free_, at) + can_time(frame);
  line_in_free_ = std::max(line_in_free_, can_free_) + serial_time(frame);
  // The USB frame the bytes completed in ends at the next boundary; the host reads them with the
  // frame after it.
  const auto since = line_in_free_ - epoch_;
  const auto frames = since / timing_.usb_frame + 1;
  return epoch_ + (frames + 1) * timing_.usb_frame;
}

}  // namespace bytewrist::emu
