#include "adapter_loop.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::emu_program {
namespace {

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

Expected<AdapterPty, std::string> AdapterPty::create(const std::string& path) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master < 0) return unexpected("cannot make a pseudo-terminal: " + errno_text());
  const char* name =
      ::grantpt(master) == 0 && ::unlockpt(master) == 0 ? ::ptsname(master) : nullptr;
  if (name == nullptr) {
    const std::string why = errno_text();
    ::close(master);
    return unexpected("cannot unlock the pseudo-terminal: " + why);
  }
  const std::string device = name;
  const int slave = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) {
    const std::string why = errno_text();
    ::close(master);
    return unexpected("cannot open " + device + ": " + why);
  }
  // Raw from the start: a terminal's default echo would send the host's bytes straight back.
  termios raw{};
  ::tcgetattr(slave, &raw);
  ::cfmakeraw(&raw);
  ::tcsetattr(slave, TCSANOW, &raw);
  struct stat existing {};
  if (::lstat(path.c_str(), &existing) == 0 && S_ISLNK(existing.st_mode)) ::unlink(path.c_str());
  if (::symlink(device.c_str(), path.c_str()) < 0) {
    const std::string why = errno_text();
    ::close(slave);
    ::close(master);
    return unexpected("cannot link " + path + " to " + device + ": " + why);
  }
  return AdapterPty(master, slave, device, path);
}

AdapterPty::AdapterPty(int master, int slave, std::string device, std::string link)
    : master_(master), slave_(slave), device_(std::move(device)), link_(std::move(link)) {}

AdapterPty::AdapterPty(AdapterPty&& other) noexcept
    : master_(std::exchange(other.master_, -1)),
      slave_(std::exchange(other.slave_, -1)),
      device_(std::move(other.device_)),
      link_(std::exchange(other.link_, {})) {}

AdapterPty::~AdapterPty() {
  unplug();
}

void AdapterPty::unplug() {
  if (master_ < 0) return;
  ::close(slave_);
  ::close(master_);
  master_ = slave_ = -1;
  if (!link_.empty()) ::unlink(link_.c_str());
}

AdapterLoop::AdapterLoop(emu::Emulator& emulator, AdapterPty& pty,
                         const emu::UsbModuleTiming& timing, int control_fd,
                         std::function<std::vector<std::string>()> read_control,
                         std::function<void(const std::string&, MonotonicTime)> on_control,
                         std::function<void()> after_turn, const sigset_t& wait_mask,
                         std::uint64_t seed, MonotonicTime start)
    : emulator_(emulator),
      pty_(pty),
      link_(timing, start),
      control_fd_(control_fd),
      read_control_(std::move(read_control)),
      on_control_(std::move(on_control)),
      after_turn_(std::move(after_turn)),
      wait_mask_(wait_mask),
      random_(seed) {}

void AdapterLoop::run(const volatile sig_atomic_t& stop) {
  MonotonicTime now = rt::now();
  while (!stop) {
    wait(next_event(now));
    if (stop) break;
    now = rt::now();
    read_host(now);
    control(now);
    deliver(now);
    write_host(now);
    after_turn_();
  }
}

MonotonicTime AdapterLoop::next_event(MonotonicTime now) const {
  MonotonicTime next = emulator_.next_wake(now);
  if (!to_drives_.empty()) next = std::min(next, to_drives_.front().at);
  if (!to_host_.empty()) next = std::min(next, to_host_.front().at);
  return next;
}

void AdapterLoop::wait(MonotonicTime until) {
  const auto ns = std::max<std::int64_t>(
      0, std::chrono::duration_cast<std::chrono::nanoseconds>(until - rt::now()).count());
  const timespec timeout{static_cast<time_t>(ns / 1'000'000'000),
                         static_cast<long>(ns % 1'000'000'000)};
  pollfd fds[2] = {{pty_.fd(), POLLIN, 0}, {control_fd_, POLLIN, 0}};
  ::ppoll(fds, 2, &timeout, &wait_mask_);
  control_ready_ = control_fd_ >= 0 && (fds[1].revents & POLLIN) != 0;
}

void AdapterLoop::read_host(MonotonicTime now) {
  if (!pty_.plugged()) return;
  for (;;) {
    const std::span<std::uint8_t> space = parser_.space();
    const ssize_t n = ::read(pty_.fd(), space.data(), space.size());
    if (n <= 0) break;
    parser_.commit(static_cast<std::size_t>(n));
    while (auto frame = parser_.next()) {
      spdlog::debug("recv {}", robstride::format_cansend(*frame).view());
      ++frames_in_;
      if (auto on_bus = link_.to_bus(*frame, now)) {
        to_drives_.push_back({*frame, *on_bus});
      } else {
        spdlog::warn("module: CAN backlog full, {} dropped",
                     robstride::format_cansend(*frame).view());
      }
    }
  }
}

void AdapterLoop::control(MonotonicTime now) {
  if (!control_ready_) return;
  for (const std::string& line : read_control_()) {
    unsigned long bytes = 0;
    char end = 0;
    if (line == "unplug") {
      pty_.unplug();
      to_host_.clear();
      spdlog::info("injected: {}", line);
    } else if (std::sscanf(line.c_str(), "garbage %lu%c", &bytes, &end) == 1 && bytes > 0 &&
               bytes <= 65536) {
      write_garbage(bytes);
      spdlog::info("injected: {}", line);
    } else {
      on_control_(line, now);
    }
  }
}

void AdapterLoop::deliver(MonotonicTime now) {
  while (!to_drives_.empty() && to_drives_.front().at <= now) {
    emulator_.on_frame(to_drives_.front().frame, to_drives_.front().at);
    to_drives_.pop_front();
  }
  emulator_.tick(now);
  for (const CanFrame& frame : emulator_.take_due(now)) {
    spdlog::debug("send {}", robstride::format_cansend(frame).view());
    if (pty_.plugged()) to_host_.push_back({frame, link_.to_host(frame, now)});
  }
}

void AdapterLoop::write_host(MonotonicTime now) {
  std::vector<std::uint8_t> bytes;
  while (!to_host_.empty() && to_host_.front().at <= now) {
    robstride::at::Packet packet{};
    const std::size_t n = robstride::at::encode(to_host_.front().frame, packet);
    bytes.insert(bytes.end(), packet.begin(), packet.begin() + n);
    to_host_.pop_front();
    ++frames_out_;
  }
  if (!bytes.empty()) write_all(bytes);
}

// Noise as a line sees it: random bytes, with AT leads and broken packets among them, so that a
// receiver has to resynchronise inside it.
void AdapterLoop::write_garbage(std::size_t count) {
  std::vector<std::uint8_t> bytes;
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> pick(0, 9);
  while (bytes.size() < count) {
    switch (pick(random_)) {
      case 0:  // a lead with a DLC above 8
        bytes.insert(bytes.end(), {'A', 'T', 0x90, 0x07, 0xe8, 0x0c, 0x0F});
        break;
      case 1:  // a lead and an ID word, cut short
        bytes.insert(bytes.end(), {'A', 'T', 0x14, 0x00, 0x0F});
        break;
      case 2:
        bytes.push_back('A');
        break;
      default:
        bytes.push_back(static_cast<std::uint8_t>(byte(random_)));
    }
  }
  bytes.resize(count);
  // The last bytes are a lead cut short: the packet after the noise starts inside what looks like
  // a packet, and only a receiver that searches on one byte later finds it.
  const std::uint8_t cut[] = {'A', 'T', 0x90, 0x07};
  for (std::size_t i = 0; i < std::min(count, sizeof cut); ++i) {
    bytes[count - std::min(count, sizeof cut) + i] = cut[i];
  }
  write_all(bytes);
}

void AdapterLoop::write_all(const std::vector<std::uint8_t>& bytes) {
  if (!pty_.plugged()) return;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(pty_.fd(), bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    // The host does not read (no host, or it is stalled): the module's buffer overflows.
    spdlog::debug("module: {} bytes to the host lost ({})", bytes.size() - done, errno_text());
    return;
  }
}

}  // namespace bytewrist::emu_program
