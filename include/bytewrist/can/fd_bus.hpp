// The code every CanBus implementation shares: non-blocking read and write of Linux `struct
// can_frame` records on a file descriptor, waiting with ppoll up to an absolute monotonic deadline,
// error frames turned into bus state, errno turned into typed results, counters. SocketCanBus (a
// CAN_RAW socket) and SocketPairBus (the unit-test double) differ only in how the descriptor is
// opened and how they tell whether the link is back up.
#pragma once

#include <linux/can.h>
#include <sys/socket.h>

#include <array>
#include <ctime>
#include <optional>

#include "bytewrist/can/bus.hpp"

namespace bytewrist::can {

class FdCanBus : public CanBus {
 public:
  FdCanBus(const FdCanBus&) = delete;
  FdCanBus& operator=(const FdCanBus&) = delete;
  ~FdCanBus() override;

  Status<SendError> send(const CanFrame& frame) override;
  Expected<ReceivedFrame, ReceiveError> receive(MonotonicTime deadline) override;
  // One sendmmsg / one recvmmsg of at most kMaxBatch frames.
  Expected<std::size_t, SendError> send_batch(std::span<const CanFrame> frames) override;
  Expected<std::size_t, ReceiveError> receive_batch(std::span<CanFrame> out) override;
  static constexpr std::size_t kMaxBatch = 16;

  // Asks the kernel to stamp every frame as it reaches the socket (SO_TIMESTAMPNS); returns the
  // errno when it cannot. receive_stamped() then knows each frame's arrival without a clock read.
  Status<int> stamp_receptions();
  // As receive_batch, with each frame's arrival time on the monotonic clock: the kernel's stamp
  // when stamp_receptions() is on, else the time of the read (one clock read per batch).
  Expected<std::size_t, ReceiveError> receive_stamped(std::span<ReceivedFrame> out);
  bool last_batch_full() const override { return last_batch_full_; }
  void distrust_local_frames() override { distrust_local_ = true; }
  // Whether receive_stamped's times are the kernel's arrival stamps (else the time of the read).
  bool stamping() const { return stamping_; }
  int fd() const override { return fd_; }
  BusState state() const override { return state_; }
  const BusCounters& counters() const override { return counters_; }

  // errno of the last failed read or write (0 if none), for messages.
  int last_errno() const { return last_errno_; }

 protected:
  explicit FdCanBus(int fd);  // takes ownership of a non-blocking descriptor
  FdCanBus(FdCanBus&& other) noexcept;

  // Asked while the state is interface_down: is the link usable again? (No notification arrives
  // when an interface comes back up, so the bus looks.)
  virtual bool link_is_up() const = 0;

 private:
  void mark_interface_down(int error);
  void recheck_link();
  Unexpected<SendError> send_failed(int error);
  // A raw record read from the socket: a data frame into `out` (true), or an error or remote
  // frame consumed (false). `flags`: the record's recvmsg flags (MSG_DONTROUTE: sent from this
  // computer).
  bool take_record(const can_frame& raw, int flags, CanFrame& out);
  // One recvmmsg of up to `want` records into the batch buffers: how many came (0 when none).
  Expected<int, ReceiveError> read_batch(std::size_t want);
  // One read_batch; keep(slot, index) turns batch slot `slot` into the caller's out[index] and
  // says whether it was a data frame. Returns how many were kept.
  template <class Keep>
  Expected<std::size_t, ReceiveError> read_frames(std::size_t want, Keep&& keep);
  // The kernel's SO_TIMESTAMPNS stamp of a received record, on the monotonic clock.
  std::optional<MonotonicTime> arrival_of(const mmsghdr& header);

  // Room for one SO_TIMESTAMPNS control message per batch slot.
  struct alignas(cmsghdr) StampSpace {
    char bytes[CMSG_SPACE(sizeof(timespec))];
  };

  // The batch calls' message headers, set up once (no allocation per call).
  std::array<can_frame, kMaxBatch> batch_frames_{};
  std::array<iovec, kMaxBatch> batch_iov_{};
  std::array<mmsghdr, kMaxBatch> batch_headers_{};
  std::array<StampSpace, kMaxBatch> batch_stamps_{};
  bool stamping_ = false;
  bool last_batch_full_ = false;
  bool distrust_local_ = false;
  // CLOCK_REALTIME − CLOCK_MONOTONIC, measured now and then: the kernel stamps wall-clock time.
  std::chrono::nanoseconds realtime_offset_{0};
  static constexpr std::chrono::microseconds kMaxOffsetUncertainty{100};
  std::uint32_t batches_since_offset_ = 0;

  int fd_ = -1;
  BusState state_ = BusState::ok;
  BusCounters counters_;
  int last_errno_ = 0;
};

}  // namespace bytewrist::can
