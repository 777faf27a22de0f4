// The maker's USB-CAN module (a CH340 serial bridge speaking AT packets, docs/adapters.md) as a
// CanBus: the serial device in raw 8N1 without flow control at an exact baud (termios2), read and
// written without blocking. A cycle's frames go out in one write(), everything that arrived comes
// in with one read(), parsed into frames (a partial packet is kept for the next read, garbage is
// skipped). The module has no filters: the bus applies them, as the kernel does for SocketCAN. A
// device that goes away (unplugged: EIO, ENXIO, ENODEV or a hang-up) is the interface down; the
// bus then tries to open the device again now and then, and is up again once it could.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bytewrist/can/bus.hpp"
#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/robstride/at_packet.hpp"

namespace bytewrist::can {

struct UsbModuleOptions {
  std::string device;  // e.g. /dev/ttyUSB0
  std::uint32_t baud = 921600;
  std::vector<CanFilter> filters;  // empty = receive every data frame
};

class UsbModuleBus final : public CanBus {
 public:
  static Expected<UsbModuleBus, OpenError> open(const UsbModuleOptions& options);
  UsbModuleBus(UsbModuleBus&& other) noexcept;
  UsbModuleBus& operator=(UsbModuleBus&&) = delete;
  ~UsbModuleBus() override;

  Status<SendError> send(const CanFrame& frame) override;
  Expected<ReceivedFrame, ReceiveError> receive(MonotonicTime deadline) override;
  // All of `frames` in one write() (with the unwritten rest of an earlier one before them).
  Expected<std::size_t, SendError> send_batch(std::span<const CanFrame> frames) override;
  // The frames parsed already, then one read() and the frames it completed, up to out.size().
  Expected<std::size_t, ReceiveError> receive_batch(std::span<CanFrame> out) override;
  bool last_batch_full() const override { return last_batch_full_; }
  int fd() const override { return fd_; }
  BusState state() const override { return state_; }
  const BusCounters& counters() const override { return counters_; }

  // Serial bytes that were no packet (line noise, a packet cut by a re-plug).
  std::uint64_t skipped_bytes() const { return parser_.skipped_bytes(); }
  int last_errno() const { return last_errno_; }

 private:
  UsbModuleBus(int fd, const UsbModuleOptions& options);
  // The next parsed frame that passes the filters.
  std::optional<CanFrame> next_accepted();
  bool accepted(const CanFrame& frame) const;
  // One read() into the parser: false when nothing came (or the device is gone).
  bool read_once();
  // One write() of out_; what it could not take stays in out_.
  bool flush();
  void mark_down(int error);
  // A failed read or write: the device gone, or an error counted.
  void io_failed(int error);
  void try_reopen();

  int fd_ = -1;
  UsbModuleOptions options_;
  robstride::at::PacketParser parser_;
  // Bytes for the device not yet taken by it: a batch of 16 frames and a partial one before it.
  std::array<std::uint8_t, 32 * robstride::at::kMaxPacket> out_{};
  std::size_t out_size_ = 0;
  bool last_batch_full_ = false;
  BusState state_ = BusState::ok;
  BusCounters counters_;
  int last_errno_ = 0;
  MonotonicTime next_reopen_{};
};

}  // namespace bytewrist::can
