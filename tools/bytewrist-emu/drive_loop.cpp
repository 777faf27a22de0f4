#include "drive_loop.hpp"

#include <poll.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <span>
#include <vector>

#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::emu_program {

namespace {

// A reply due within this is waited for with an absolute sleep rather than a ppoll.
constexpr std::chrono::milliseconds kShortWait{1};
// Replies due this close together go out in one batch, at the latest one's due time.
constexpr std::chrono::microseconds kCoalesce{50};
// A controller's batched send reaches this (higher-priority) process one frame at a time: each
// frame wakes it. In user-mode Linux the three frames of a cycle arrive within this of the first.
constexpr std::chrono::microseconds kSpread{150};
// When a frame comes, the loop sleeps this long before it reads: a status reply's time (no reply
// is due sooner) and the spread, so that every reply of the cycle is due when it reads. Replies
// come at most kSpread later than a drive's typical reply time, never sooner (a double faster
// than the hardware would hide a controller's timing bugs).
const std::chrono::nanoseconds kGather = emu::ReplyTiming{}.status + kSpread;

timespec relative(MonotonicClock::duration wait) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::max(wait, MonotonicClock::duration::zero()))
                      .count();
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace

DriveLoop::DriveLoop(emu::Emulator& emulator, can::SocketCanBus& bus, int control_fd,
                     std::function<void(MonotonicTime)> on_control,
                     std::function<void()> after_turn, const sigset_t& wait_mask,
                     MonotonicTime start)
    : emulator_(emulator),
      bus_(bus),
      control_fd_(control_fd),
      on_control_(std::move(on_control)),
      after_turn_(std::move(after_turn)),
      wait_mask_(wait_mask),
      now_(start) {
  if (auto stamped = bus_.stamp_receptions(); !stamped) {
    spdlog::warn("no kernel receive timestamps ({}): the clock is read after each batch",
                 std::strerror(stamped.error()));
  }
}

std::string DriveLoopCalls::describe() const {
  return fmt::format(
      "{} frames in; system calls: {} ppoll, {} recvmmsg, {} clock_gettime, {} clock_nanosleep, "
      "{} sendmmsg = {:.2f} per three frames",
      frames, ppoll, recvmmsg, clock_gettime, clock_nanosleep, sendmmsg,
      frames > 0 ? 3.0 * static_cast<double>(total()) / static_cast<double>(frames) : 0.0);
}

void DriveLoop::run(const volatile sig_atomic_t& stop, volatile sig_atomic_t& report) {
  while (!stop) {
    if (report) {
      report = 0;
      DriveLoopCalls since = calls_;
      since.ppoll -= reported_.ppoll;
      since.recvmmsg -= reported_.recvmmsg;
      since.clock_gettime -= reported_.clock_gettime;
      since.clock_nanosleep -= reported_.clock_nanosleep;
      since.sendmmsg -= reported_.sendmmsg;
      since.frames -= reported_.frames;
      spdlog::info("drive loop since the last report: {}", since.describe());
      reported_ = calls_;
    }
    const MonotonicTime wake = emulator_.next_wake(now_);
    const std::optional<MonotonicTime> reply = emulator_.next_reply_due();
    if (!more_pending_ && reply && *reply <= wake && *reply - now_ <= kShortWait) {
      const MonotonicTime until = emulator_.last_reply_due_before(*reply + kCoalesce);
      rt::sleep_until(until);
      ++calls_.clock_nanosleep;
      now_ = std::max(now_, until);
      emulator_.tick(now_);
      send_due(now_);
    } else {
      wait_and_read(stop);
    }
    after_turn_();
  }
}

void DriveLoop::wait_and_read(const volatile sig_atomic_t& stop) {
  const timespec timeout =
      relative(more_pending_ ? MonotonicClock::duration::zero() : emulator_.next_wake(now_) - now_);
  pollfd fds[2] = {{bus_.fd(), POLLIN, 0}, {control_fd_, POLLIN, 0}};
  ::ppoll(fds, control_fd_ >= 0 ? 2 : 1, &timeout, &wait_mask_);
  ++calls_.ppoll;
  if (stop) return;
  const bool readable = fds[0].revents != 0 || more_pending_;
  const bool gathered = readable && !more_pending_;
  if (gathered) {
    const timespec gather = relative(kGather);
    while (::clock_nanosleep(CLOCK_MONOTONIC, 0, &gather, nullptr) == EINTR) {
    }
    ++calls_.clock_nanosleep;
  }
  std::array<can::ReceivedFrame, can::FdCanBus::kMaxBatch> received{};
  std::size_t count = 0;
  if (readable) {
    const auto got = bus_.receive_stamped(received);
    ++calls_.recvmmsg;
    count = got ? *got : 0;
  }
  calls_.frames += count;
  more_pending_ = count == received.size();
  if (count == 0) {  // a timed wake, or the FIFO: the one place the clock is read
    const MonotonicTime real = rt::now();
    ++calls_.clock_gettime;
    // Ahead of the real time by more than a turn can explain: the wall clock the kernel's
    // stamps are converted from was stepped. Back to the real time (the bus measures its offset
    // anew at its next batches).
    now_ = now_ > real + kShortWait ? real : std::max(now_, real);
  }
  if (control_fd_ >= 0 && (fds[1].revents & POLLIN)) on_control_(now_);
  MonotonicTime frame_time = now_;
  std::optional<MonotonicTime> first_arrival;
  for (std::size_t i = 0; i < count; ++i) {
    spdlog::debug("recv {}", robstride::format_cansend(received[i].frame).view());
    frame_time = std::max(frame_time, received[i].received_at);
    first_arrival =
        std::min(first_arrival.value_or(received[i].received_at), received[i].received_at);
    emulator_.on_frame(received[i].frame, frame_time);
  }
  // With the kernel's stamps, having slept kGather after the first frame came, it is at least
  // that late now (without them the times are of the read, after the gather, already).
  now_ = frame_time;
  if (gathered && first_arrival && bus_.stamping()) now_ = std::max(now_, *first_arrival + kGather);
  emulator_.tick(now_);
  send_due(now_);
}

void DriveLoop::send_due(MonotonicTime now) {
  const std::vector<CanFrame> due = emulator_.take_due(now);
  for (const auto& frame : due) spdlog::debug("send {}", robstride::format_cansend(frame).view());
  for (std::size_t first = 0; first < due.size();) {
    const std::span<const CanFrame> batch(due.data() + first,
                                          std::min(due.size() - first, can::FdCanBus::kMaxBatch));
    const auto sent = bus_.send_batch(batch);
    ++calls_.sendmmsg;
    if (!sent || *sent < batch.size()) {
      spdlog::warn("send: {} of {} replies not sent ({})", batch.size() - (sent ? *sent : 0),
                   batch.size(), sent ? "transmit queue full" : can::to_string(sent.error()));
    }
    first += batch.size();
  }
}

}  // namespace bytewrist::emu_program
