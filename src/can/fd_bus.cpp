#include "bytewrist/can/fd_bus.hpp"
#include "bytewrist/rt/clock.hpp"

#include <linux/can.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <optional>
#include <utility>

#include "error_frame.hpp"

namespace bytewrist::can {
namespace {

bool is_interface_gone(int error) {
  // ENETDOWN: link down; ENODEV/ENXIO: interface removed; EPIPE: the test double's peer closed.
  return error == ENETDOWN || error == ENODEV || error == ENXIO || error == EPIPE;
}

timespec to_timespec(MonotonicClock::duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

can_frame to_raw(const CanFrame& frame) {
  can_frame raw{};
  raw.can_id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  raw.len = frame.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : frame.len;
  std::memcpy(raw.data, frame.data.data(), raw.len);
  return raw;
}

}  // namespace

FdCanBus::FdCanBus(int fd) : fd_(fd) {
  for (std::size_t i = 0; i < kMaxBatch; ++i) {
    batch_iov_[i] = iovec{&batch_frames_[i], sizeof(can_frame)};
    batch_headers_[i].msg_hdr.msg_iov = &batch_iov_[i];
    batch_headers_[i].msg_hdr.msg_iovlen = 1;
  }
}

FdCanBus::FdCanBus(FdCanBus&& other) noexcept : FdCanBus(std::exchange(other.fd_, -1)) {
  state_ = other.state_;
  counters_ = other.counters_;
  last_errno_ = other.last_errno_;
  stamping_ = other.stamping_;
  realtime_offset_ = other.realtime_offset_;
}

FdCanBus::~FdCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

void FdCanBus::mark_interface_down(int error) {
  last_errno_ = error;
  ++counters_.io_errors;
  state_ = BusState::interface_down;
}

void FdCanBus::recheck_link() {
  if (state_ == BusState::interface_down && link_is_up()) state_ = BusState::ok;
}

Unexpected<SendError> FdCanBus::send_failed(int error) {
  if (error == ENOBUFS || error == EAGAIN) {
    ++counters_.tx_dropped;
    return unexpected(SendError::queue_full);
  }
  if (is_interface_gone(error)) {
    mark_interface_down(error);
    return unexpected(SendError::interface_down);
  }
  last_errno_ = error;
  ++counters_.io_errors;
  return unexpected(SendError::io_error);
}

Status<SendError> FdCanBus::send(const CanFrame& frame) {
  const can_frame raw = to_raw(frame);
  const ssize_t n = ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    ++counters_.tx;
    if (state_ == BusState::interface_down) state_ = BusState::ok;
    return Ok{};
  }
  return send_failed(n < 0 ? errno : EIO);
}

Expected<std::size_t, SendError> FdCanBus::send_batch(std::span<const CanFrame> frames) {
  const std::size_t count = std::min(frames.size(), kMaxBatch);
  for (std::size_t i = 0; i < count; ++i) {
    batch_frames_[i] = to_raw(frames[i]);
    // The headers are shared with the receive side, whose timestamp buffers must not go out.
    batch_headers_[i].msg_hdr.msg_control = nullptr;
    batch_headers_[i].msg_hdr.msg_controllen = 0;
  }
  const int n = ::sendmmsg(fd_, batch_headers_.data(), static_cast<unsigned>(count),
                           MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n < 0) {
    auto failed = send_failed(errno);  // counts the first frame's drop
    if (failed.error == SendError::queue_full) counters_.tx_dropped += frames.size() - 1;
    return failed;
  }
  const auto sent = static_cast<std::size_t>(n);
  counters_.tx += sent;
  counters_.tx_dropped += frames.size() - sent;
  if (sent > 0 && state_ == BusState::interface_down) state_ = BusState::ok;
  return sent;
}

bool FdCanBus::take_record(const can_frame& raw, int flags, CanFrame& out) {
  std::array<std::uint8_t, 8> data{};
  std::memcpy(data.data(), raw.data, sizeof raw.data);
  // CAN_RAW sets MSG_DONTROUTE on a frame another local socket sent (never on the bus's own).
  const bool from_this_host = distrust_local_ && (flags & MSG_DONTROUTE) != 0;
  if (raw.can_id & CAN_ERR_FLAG) {
    if (from_this_host) return false;  // a program's forgery, not the controller's report
    ++counters_.error_frames;
    state_ = apply_error_frame(state_, raw.can_id & CAN_ERR_MASK, data);
    return false;
  }
  if (raw.can_id & CAN_RTR_FLAG) return false;  // RobStride never uses remote frames
  ++counters_.rx;
  out.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  out.id = raw.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.len = raw.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : raw.len;
  out.data = data;
  out.from_this_host = from_this_host;
  return true;
}

Expected<int, ReceiveError> FdCanBus::read_batch(std::size_t want) {
  recheck_link();
  want = std::min(want, kMaxBatch);
  if (want == 0) return 0;
  if (stamping_) {
    for (std::size_t i = 0; i < want; ++i) {
      batch_headers_[i].msg_hdr.msg_control = batch_stamps_[i].bytes;
      batch_headers_[i].msg_hdr.msg_controllen = sizeof batch_stamps_[i].bytes;
    }
  }
  const int n =
      ::recvmmsg(fd_, batch_headers_.data(), static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
  last_batch_full_ = n == static_cast<int>(want);
  if (n >= 0) return n;
  const int error = errno;
  if (error == EAGAIN || error == EINTR) {
    if (state_ == BusState::interface_down) return unexpected(ReceiveError::interface_down);
    return 0;
  }
  if (is_interface_gone(error)) {
    mark_interface_down(error);
    return unexpected(ReceiveError::interface_down);
  }
  last_errno_ = error;
  ++counters_.io_errors;
  return unexpected(ReceiveError::io_error);
}

template <class Keep>
Expected<std::size_t, ReceiveError> FdCanBus::read_frames(std::size_t want, Keep&& keep) {
  const auto read = read_batch(want);
  if (!read) return unexpected(read.error());
  std::size_t got = 0;
  for (int i = 0; i < *read; ++i) {
    const unsigned length = batch_headers_[i].msg_len;
    if (length == 0) {  // end of stream: only the socketpair double has one (its peer is gone)
      mark_interface_down(EPIPE);
      if (got == 0) return unexpected(ReceiveError::interface_down);
      break;
    }
    if (length != sizeof(can_frame)) {  // a short record is not a CAN frame
      ++counters_.io_errors;
      continue;
    }
    if (keep(static_cast<std::size_t>(i), got)) ++got;
  }
  return got;
}

Expected<std::size_t, ReceiveError> FdCanBus::receive_batch(std::span<CanFrame> out) {
  return read_frames(out.size(), [&](std::size_t slot, std::size_t index) {
    return take_record(batch_frames_[slot], batch_headers_[slot].msg_hdr.msg_flags, out[index]);
  });
}

Status<int> FdCanBus::stamp_receptions() {
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) return unexpected(errno);
  stamping_ = true;
  realtime_offset_ = rt::realtime_minus_monotonic(8).offset;
  batches_since_offset_ = 0;
  return Ok{};
}

std::optional<MonotonicTime> FdCanBus::arrival_of(const mmsghdr& header) {
  for (cmsghdr* c = CMSG_FIRSTHDR(&header.msg_hdr); c != nullptr;
       c = CMSG_NXTHDR(const_cast<msghdr*>(&header.msg_hdr), c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec stamp{};
      std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
      const std::int64_t ns = static_cast<std::int64_t>(stamp.tv_sec) * 1'000'000'000 +
                              stamp.tv_nsec - realtime_offset_.count();
      return from_ns(ns);
    }
  }
  return std::nullopt;
}

Expected<std::size_t, ReceiveError> FdCanBus::receive_stamped(std::span<ReceivedFrame> out) {
  // The wall clock can be stepped (NTP): the offset is measured again every 256 batches (each
  // measurement is three clock reads, system calls where there is no vDSO).
  if (stamping_ && ++batches_since_offset_ >= 256) {
    // A reading that a stall widened would skew every arrival by half its width: kept only when
    // narrow (a real step of the wall clock shows in a narrow reading just as well).
    const rt::ClockOffset reading = rt::realtime_minus_monotonic();
    if (reading.uncertainty <= kMaxOffsetUncertainty) realtime_offset_ = reading.offset;
    batches_since_offset_ = 0;
  }
  std::optional<MonotonicTime> read_at;  // without kernel stamps: one clock read per batch
  return read_frames(out.size(), [&](std::size_t slot, std::size_t index) {
    if (!take_record(batch_frames_[slot], batch_headers_[slot].msg_hdr.msg_flags,
                     out[index].frame)) {
      return false;
    }
    std::optional<MonotonicTime> arrival;
    if (stamping_) arrival = arrival_of(batch_headers_[slot]);
    if (!arrival) {
      if (!read_at) read_at = rt::now();
      arrival = read_at;
    }
    out[index].received_at = *arrival;
    return true;
  });
}

Expected<ReceivedFrame, ReceiveError> FdCanBus::receive(MonotonicTime deadline) {
  recheck_link();
  for (;;) {
    can_frame raw{};
    iovec part{&raw, sizeof raw};
    msghdr header{};
    header.msg_iov = &part;
    header.msg_iovlen = 1;
    const ssize_t n = ::recvmsg(fd_, &header, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      ReceivedFrame received;
      if (!take_record(raw, header.msg_flags, received.frame)) continue;
      received.received_at = rt::now();
      return received;
    }
    if (n == 0) {  // end of stream: only the socketpair double has one (its peer is gone)
      mark_interface_down(EPIPE);
      return unexpected(ReceiveError::interface_down);
    }
    if (n > 0) {  // a short record is not a CAN frame
      ++counters_.io_errors;
      continue;
    }
    const int error = errno;
    if (error == EINTR) continue;
    if (is_interface_gone(error)) {
      mark_interface_down(error);
      return unexpected(ReceiveError::interface_down);
    }
    if (error != EAGAIN) {
      last_errno_ = error;
      ++counters_.io_errors;
      return unexpected(ReceiveError::io_error);
    }
    const MonotonicTime now = rt::now();
    if (now >= deadline) {
      return unexpected(state_ == BusState::interface_down ? ReceiveError::interface_down
                                                           : ReceiveError::timed_out);
    }
    pollfd pfd{fd_, POLLIN, 0};
    const timespec timeout = to_timespec(deadline - now);
    if (::ppoll(&pfd, 1, &timeout, nullptr) < 0 && errno != EINTR) {
      last_errno_ = errno;
      ++counters_.io_errors;
      return unexpected(ReceiveError::io_error);
    }
  }
}

}  // namespace bytewrist::can
