// bytewrist-emu --config FILE [--iface IF]: one emulated RobStride motor for each motor of the
// config, on a SocketCAN interface, in the foreground until SIGTERM/SIGINT; logs to stderr.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cerrno>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/emu/emulator.hpp"
#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/setup.hpp"

namespace {

using bytewrist::MonotonicClock;
using bytewrist::MonotonicTime;
namespace emu = bytewrist::emu;

volatile sig_atomic_t stop_requested = 0;
void on_stop_signal(int) {
  stop_requested = 1;
}

// The control FIFO: lines of fault-injection commands. Opened read-write so that writers coming
// and going never make it report end-of-file.
class ControlFifo {
 public:
  bool open(const std::string& path) {
    if (::mkfifo(path.c_str(), 0600) < 0 && errno != EEXIST) return false;
    fd_ = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    return fd_ >= 0;
  }
  ~ControlFifo() {
    if (fd_ >= 0) ::close(fd_);
  }
  int fd() const { return fd_; }
  // Complete lines read so far.
  std::vector<std::string> read_lines() {
    std::vector<std::string> lines;
    char buffer[512];
    ssize_t n;
    while ((n = ::read(fd_, buffer, sizeof buffer)) > 0) pending_.append(buffer, n);
    std::size_t newline;
    while ((newline = pending_.find('\n')) != std::string::npos) {
      lines.push_back(pending_.substr(0, newline));
      pending_.erase(0, newline + 1);
    }
    return lines;
  }

 private:
  int fd_ = -1;
  std::string pending_;
};

void apply(emu::Emulator& emulator, const std::string& line, MonotonicTime now) {
  auto injection = emu::parse_injection(line);
  if (!injection) {
    spdlog::error("injection '{}': {}", line, injection.error().message());
    return;
  }
  if (auto applied = emulator.inject(*injection, now); !applied) {
    spdlog::error("injection '{}': {}", line, applied.error().message());
    return;
  }
  spdlog::info("injected: {}", line);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bytewrist-emu: emulated RobStride motors on a CAN interface"};
  std::string config_path;
  std::string iface;
  std::string log_level = "info";
  std::string control_path;
  std::vector<std::string> injections;
  std::uint64_t seed = 1;
  emu::PhysicsParams physics;
  int rt_priority = 0;
  app.add_option("--config", config_path, "wrist configuration (motors, models, host ID)")
      ->required();
  app.add_option("--iface", iface, "CAN interface (default: the config's can.interface)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--control", control_path,
                 "FIFO to create and read fault-injection lines from at run time");
  app.add_option("--inject", injections,
                 "fault injection at start, e.g. 'silent 2', 'late 1 5ms', 'position 3 0.3'");
  app.add_option("--seed", seed, "seed of the random drops and jitter");
  // Hardware drives answer within their reply time whatever the host is doing; on a shared CPU
  // (user-mode Linux has one) the emulator stands in for them only if it runs ahead of the
  // controller under test and of its clients. It sleeps between frames, so a priority is safe.
  app.add_option("--rt-priority", rt_priority,
                 "SCHED_FIFO priority 1..99 (0: normal scheduling), ahead of the daemon's loop")
      ->check(CLI::Range(0, 99));
  app.add_option("--inertia", physics.inertia, "kg·m²")->check(CLI::PositiveNumber);
  app.add_option("--viscous", physics.viscous, "N·m·s/rad")->check(CLI::NonNegativeNumber);
  app.add_option("--coulomb", physics.coulomb, "N·m")->check(CLI::NonNegativeNumber);
  app.add_option("--ambient", physics.ambient, "°C");
  app.add_option("--heating", physics.heating, "°C/s per (N·m)²")->check(CLI::NonNegativeNumber);
  app.add_option("--cooling-time", physics.cooling_time, "s")->check(CLI::PositiveNumber);
  app.add_option("--over-temperature", physics.over_temperature, "°C fault threshold");
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("bytewrist-emu");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  auto config = bytewrist::config::load_config_file(config_path);
  if (!config) {
    spdlog::error("{}: {}", config_path, config.error().what());
    return 78;
  }
  if (iface.empty()) iface = config->can.interface;
  for (const std::string& warning :
       bytewrist::rt::apply_rt_setup({rt_priority, -1, false}).warnings)
    spdlog::warn("{}", warning);

  const MonotonicTime start = bytewrist::rt::now();
  std::vector<emu::MotorSetup> setups;
  for (const auto& motor : config->motors) {
    auto model = bytewrist::robstride::find_model(motor.model);
    if (!model) {
      spdlog::error("motor {}: {}", motor.id, model.error().message());
      return 78;
    }
    emu::MotorSetup setup;
    setup.id = static_cast<std::uint8_t>(motor.id);
    setup.ranges = *model;
    setup.host = static_cast<std::uint8_t>(config->can.host_id);
    setup.physics = physics;
    setup.seed = seed;
    setups.push_back(setup);
    spdlog::info("motor {} ({}), host 0x{:02X}: {}", motor.id, motor.model, config->can.host_id,
                 physics.describe());
  }
  emu::Emulator emulator(setups, start);
  for (const std::string& line : injections) {
    auto injection = emu::parse_injection(line);
    if (!injection) {
      spdlog::error("--inject '{}': {}", line, injection.error().message());
      return 2;
    }
    if (auto applied = emulator.inject(*injection, start); !applied) {
      spdlog::error("--inject '{}': {}", line, applied.error().message());
      return 2;
    }
    spdlog::info("injected: {}", line);
  }

  bytewrist::can::SocketCanOptions options;
  options.interface = iface;  // no filters: a motor sees every frame and picks its own
  auto bus = bytewrist::can::SocketCanBus::open(options);
  if (!bus) {
    spdlog::error("{}", bus.error().message);
    return 1;
  }
  ControlFifo control;
  if (!control_path.empty() && !control.open(control_path)) {
    spdlog::error("cannot create the control FIFO {}: {}", control_path, std::strerror(errno));
    return 1;
  }

  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigset_t wait_mask;
  sigprocmask(SIG_BLOCK, &stop_signals,
              &wait_mask);  // delivered only inside ppoll: no lost wake-up
  sigdelset(&wait_mask, SIGTERM);
  sigdelset(&wait_mask, SIGINT);

  // What each motor does, as it changes: mode and latched faults.
  struct Seen {
    bytewrist::robstride::MotorMode mode;
    std::uint8_t faults;
  };
  std::vector<Seen> seen;
  for (const auto& motor : emulator.motors()) seen.push_back({motor.mode(), motor.faults()});
  const auto log_changes = [&] {
    for (std::size_t i = 0; i < seen.size(); ++i) {
      const auto& motor = emulator.motors()[i];
      if (motor.mode() == seen[i].mode && motor.faults() == seen[i].faults) continue;
      seen[i] = {motor.mode(), motor.faults()};
      spdlog::info("motor {}: mode {}, faults 0x{:02X}, position {:.4f} rad, {:.1f} °C", motor.id(),
                   bytewrist::robstride::mode_name(motor.mode()), motor.faults(),
                   motor.state().position, motor.state().temperature);
    }
  };

  spdlog::info("emulating {} motor(s) on {}", setups.size(), iface);
  bytewrist::can::BusState last_state = bus->state();
  // The kernel stamps each frame's arrival, so the drives know when a command came without
  // reading the clock; a reply due within kShortWait is waited for with one absolute sleep. A
  // cycle's three frames then cost four system calls: wait (ppoll), take them all (recvmmsg),
  // sleep to the replies' due time (clock_nanosleep), send them all (sendmmsg).
  constexpr auto kShortWait = std::chrono::milliseconds(1);
  // Replies due this close together (a cycle's frames arrive microseconds apart on vcan) go out
  // in one batch, at the latest one's due time.
  constexpr auto kCoalesce = std::chrono::microseconds(50);
  // The system calls of the main loop, counted where they are made, for the log at exit.
  struct Calls {
    std::uint64_t ppoll = 0, recvmmsg = 0, clock_gettime = 0, clock_nanosleep = 0, sendmmsg = 0;
    std::uint64_t frames = 0;
  } calls;
  if (auto stamped = bus->stamp_receptions(); !stamped) {
    spdlog::warn("no kernel receive timestamps ({}): the clock is read after each batch",
                 std::strerror(stamped.error()));
  }
  std::array<bytewrist::can::ReceivedFrame, bytewrist::can::FdCanBus::kMaxBatch> received{};
  MonotonicTime now = start;
  bool more_pending = false;
  const auto send_due = [&] {
    const std::vector<bytewrist::CanFrame> due = emulator.take_due(now);
    for (const auto& frame : due)
      spdlog::debug("send {}", bytewrist::robstride::format_cansend(frame).view());
    for (std::size_t first = 0; first < due.size();) {
      const std::span<const bytewrist::CanFrame> batch(
          due.data() + first, std::min(due.size() - first, bytewrist::can::FdCanBus::kMaxBatch));
      const auto sent = bus->send_batch(batch);
      ++calls.sendmmsg;
      if (!sent || *sent < batch.size()) {
        spdlog::warn("send: {} of {} replies not sent ({})", batch.size() - (sent ? *sent : 0),
                     batch.size(),
                     sent ? "transmit queue full" : bytewrist::can::to_string(sent.error()));
      }
      first += batch.size();
    }
  };
  while (!stop_requested) {
    const MonotonicTime wake = emulator.next_wake(now);
    const std::optional<MonotonicTime> reply = emulator.next_reply_due();
    if (!more_pending && reply && *reply <= wake && *reply - now <= kShortWait) {
      const MonotonicTime until = emulator.last_reply_due_before(*reply + kCoalesce);
      bytewrist::rt::sleep_until(until);
      ++calls.clock_nanosleep;
      now = std::max(now, until);
      emulator.tick(now);
      send_due();
      continue;
    }
    const auto wait = more_pending ? MonotonicClock::duration::zero()
                                   : std::max(wake - now, MonotonicClock::duration::zero());
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count();
    const timespec timeout{static_cast<time_t>(ns / 1'000'000'000), ns % 1'000'000'000};
    pollfd fds[2] = {{bus->fd(), POLLIN, 0}, {control.fd(), POLLIN, 0}};
    ::ppoll(fds, control.fd() >= 0 ? 2 : 1, &timeout, &wait_mask);
    ++calls.ppoll;
    if (stop_requested) break;
    const auto got = (fds[0].revents != 0 || more_pending)
                         ? bus->receive_stamped(received)
                         : decltype(bus->receive_stamped(received))(std::size_t{0});
    const std::size_t count = got ? *got : 0;
    if (fds[0].revents != 0 || more_pending) ++calls.recvmmsg;
    calls.frames += count;
    more_pending = count == received.size();
    if (count == 0) {  // a timed wake, or the FIFO
      now = std::max(now, bytewrist::rt::now());
      ++calls.clock_gettime;
    }
    if (control.fd() >= 0 && (fds[1].revents & POLLIN)) {
      for (const std::string& line : control.read_lines()) apply(emulator, line, now);
    }
    for (std::size_t i = 0; i < count; ++i) {
      spdlog::debug("recv {}", bytewrist::robstride::format_cansend(received[i].frame).view());
      now = std::max(now, received[i].received_at);
      emulator.on_frame(received[i].frame, now);
    }
    emulator.tick(now);
    send_due();
    log_changes();
    if (bus->state() != last_state) {
      last_state = bus->state();
      spdlog::warn("bus state: {}", bytewrist::can::to_string(last_state));
    }
  }
  const std::uint64_t total =
      calls.ppoll + calls.recvmmsg + calls.clock_gettime + calls.clock_nanosleep + calls.sendmmsg;
  spdlog::info(
      "stopping: {} frames in; system calls of the main loop: {} ppoll, {} recvmmsg, {} "
      "clock_gettime, {} clock_nanosleep, {} sendmmsg = {:.2f} per three frames",
      calls.frames, calls.ppoll, calls.recvmmsg, calls.clock_gettime, calls.clock_nanosleep,
      calls.sendmmsg,
      calls.frames > 0 ? 3.0 * static_cast<double>(total) / static_cast<double>(calls.frames)
                       : 0.0);
  return 0;
}
