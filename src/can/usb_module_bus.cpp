#include "bytewrist/can/usb_module_bus.hpp"

// termios2 (exact baud rates through BOTHER) lives in the kernel's headers, which clash with
// glibc's <termios.h>: this file uses the ioctls only.
#include <asm/termbits.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "bytewrist/rt/clock.hpp"

namespace bytewrist::can {
namespace {

constexpr std::chrono::milliseconds kReopenInterval{200};

bool is_device_gone(int error) {
  return error == EIO || error == ENXIO || error == ENODEV || error == EPIPE || error == EBADF;
}

// Raw 8N1, no flow control, the exact baud. VMIN 1: with O_NONBLOCK a read with nothing there
// says EAGAIN, so that 0 means a hang-up (VMIN 0 would return 0 for both).
int configure(int fd, std::uint32_t baud) {
  termios2 tio{};
  if (::ioctl(fd, TCGETS2, &tio) < 0) return errno;
  tio.c_iflag = 0;
  tio.c_oflag = 0;
  tio.c_lflag = 0;
  tio.c_cflag = CS8 | CREAD | CLOCAL | BOTHER;
  tio.c_ispeed = baud;
  tio.c_ospeed = baud;
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (::ioctl(fd, TCSETS2, &tio) < 0) return errno;
  ::ioctl(fd, TIOCEXCL);  // one opener: a second process on the module would garble it
  ::ioctl(fd, TCFLSH, TCIOFLUSH);
  return 0;
}

Expected<int, int> open_device(const UsbModuleOptions& options) {
  const int fd = ::open(options.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return unexpected(errno);
  if (const int error = configure(fd, options.baud); error != 0) {
    ::close(fd);
    return unexpected(error);
  }
  return fd;
}

}  // namespace

Expected<UsbModuleBus, OpenError> UsbModuleBus::open(const UsbModuleOptions& options) {
  auto fd = open_device(options);
  if (!fd) {
    const int error = fd.error();
    const std::string what = "the RobStride USB-CAN module at " + options.device + ": ";
    using Kind = OpenError::Kind;
    if (error == ENOENT || error == ENODEV || error == ENXIO) {
      return unexpected(OpenError{Kind::no_such_interface, error,
                                  "no device " + options.device + " (is the module plugged in?)"});
    }
    if (error == EACCES || error == EPERM) {
      return unexpected(OpenError{
          Kind::permission_denied, error,
          "cannot open " + what + std::strerror(error) + " (add the user to the dialout group)"});
    }
    if (error == ENOTTY || error == EINVAL) {
      return unexpected(OpenError{
          Kind::bad_interface_name, error,
          "cannot set up " + what + "not a serial device (" + std::strerror(error) + ")"});
    }
    return unexpected(OpenError{Kind::system_error, error,
                                "cannot open " + what + std::strerror(error) +
                                    (error == EBUSY ? " (another program has it open)" : "")});
  }
  return UsbModuleBus(*fd, options);
}

UsbModuleBus::UsbModuleBus(int fd, const UsbModuleOptions& options) : fd_(fd), options_(options) {}

UsbModuleBus::UsbModuleBus(UsbModuleBus&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      options_(std::move(other.options_)),
      parser_(other.parser_),
      out_(other.out_),
      out_size_(other.out_size_),
      last_batch_full_(other.last_batch_full_),
      state_(other.state_),
      counters_(other.counters_),
      last_errno_(other.last_errno_),
      next_reopen_(other.next_reopen_) {}

UsbModuleBus::~UsbModuleBus() {
  if (fd_ >= 0) ::close(fd_);
}

void UsbModuleBus::mark_down(int error) {
  last_errno_ = error;
  ++counters_.io_errors;
  state_ = BusState::interface_down;
  out_size_ = 0;
}

void UsbModuleBus::io_failed(int error) {
  if (is_device_gone(error)) {
    mark_down(error);
    return;
  }
  last_errno_ = error;
  ++counters_.io_errors;
}

void UsbModuleBus::try_reopen() {
  const MonotonicTime now = rt::now();
  if (now < next_reopen_) return;
  next_reopen_ = now + kReopenInterval;
  auto fd = open_device(options_);
  if (!fd) return;
  if (fd_ >= 0) ::close(fd_);
  fd_ = *fd;
  parser_ = {};
  state_ = BusState::ok;
}

bool UsbModuleBus::accepted(const CanFrame& frame) const {
  if (options_.filters.empty()) return true;
  return std::any_of(options_.filters.begin(), options_.filters.end(), [&](const CanFilter& f) {
    return f.extended == frame.extended && (frame.id & f.mask) == (f.id & f.mask);
  });
}

std::optional<CanFrame> UsbModuleBus::next_accepted() {
  while (auto frame = parser_.next()) {
    if (accepted(*frame)) {
      ++counters_.rx;
      return frame;
    }
  }
  return std::nullopt;
}

bool UsbModuleBus::read_once() {
  const std::span<std::uint8_t> space = parser_.space();
  const ssize_t n = ::read(fd_, space.data(), space.size());
  if (n > 0) {
    parser_.commit(static_cast<std::size_t>(n));
    return true;
  }
  // A non-blocking terminal with nothing to read says EAGAIN; 0 is a hang-up.
  const int error = n == 0 ? EIO : errno;
  if (error == EAGAIN || error == EINTR) return false;
  io_failed(error);
  return false;
}

bool UsbModuleBus::flush() {
  if (out_size_ == 0) return true;
  const ssize_t n = ::write(fd_, out_.data(), out_size_);
  if (n < 0) {
    const int error = errno;
    if (error == EAGAIN || error == EINTR) return true;  // the line is full: the bytes wait
    io_failed(error);
    return false;
  }
  const auto written = static_cast<std::size_t>(n);
  std::memmove(out_.data(), out_.data() + written, out_size_ - written);
  out_size_ -= written;
  return true;
}

Expected<std::size_t, SendError> UsbModuleBus::send_batch(std::span<const CanFrame> frames) {
  if (state_ == BusState::interface_down) try_reopen();
  if (state_ == BusState::interface_down) {
    counters_.tx_dropped += frames.size();
    return unexpected(SendError::interface_down);
  }
  std::size_t queued = 0;
  for (const CanFrame& frame : frames) {
    if (out_.size() - out_size_ < robstride::at::kMaxPacket) break;
    const std::size_t n =
        robstride::at::encode(frame, std::span<std::uint8_t, robstride::at::kMaxPacket>(
                                         out_.data() + out_size_, robstride::at::kMaxPacket));
    if (n == 0) break;  // no packet carries it: as a refused frame, it and the rest are not sent
    out_size_ += n;
    ++queued;
  }
  counters_.tx_dropped += frames.size() - queued;
  if (!flush()) {
    counters_.tx_dropped += queued;
    return unexpected(state_ == BusState::interface_down ? SendError::interface_down
                                                         : SendError::io_error);
  }
  counters_.tx += queued;
  if (queued == 0 && !frames.empty()) return unexpected(SendError::queue_full);
  return queued;
}

Status<SendError> UsbModuleBus::send(const CanFrame& frame) {
  auto sent = send_batch(std::span<const CanFrame>(&frame, 1));
  if (!sent) return unexpected(sent.error());
  return Ok{};
}

Expected<std::size_t, ReceiveError> UsbModuleBus::receive_batch(std::span<CanFrame> out) {
  if (state_ == BusState::interface_down) try_reopen();
  if (state_ == BusState::interface_down) return unexpected(ReceiveError::interface_down);
  std::size_t got = 0;
  const auto drain = [&] {
    while (got < out.size()) {
      auto frame = next_accepted();
      if (!frame) break;
      out[got++] = *frame;
    }
  };
  drain();
  if (got < out.size() && read_once()) drain();
  last_batch_full_ = got == out.size();
  if (got == 0 && state_ == BusState::interface_down) {
    return unexpected(ReceiveError::interface_down);
  }
  return got;
}

Expected<ReceivedFrame, ReceiveError> UsbModuleBus::receive(MonotonicTime deadline) {
  for (;;) {
    if (state_ == BusState::interface_down) try_reopen();
    if (state_ == BusState::interface_down) return unexpected(ReceiveError::interface_down);
    if (auto frame = next_accepted()) return ReceivedFrame{*frame, rt::now()};
    if (read_once()) continue;
    if (state_ == BusState::interface_down) continue;
    const auto left = deadline - rt::now();
    if (left <= MonotonicClock::duration::zero()) return unexpected(ReceiveError::timed_out);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    const timespec wait{static_cast<time_t>(ns / 1'000'000'000),
                        static_cast<long>(ns % 1'000'000'000)};
    pollfd p{fd_, POLLIN, 0};
    if (::ppoll(&p, 1, &wait, nullptr) > 0 && (p.revents & (POLLHUP | POLLERR)) &&
        !(p.revents & POLLIN)) {
      mark_down(EIO);
    }
  }
}

}  // namespace bytewrist::can
