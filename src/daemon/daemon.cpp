#include "bytewrist/daemon/daemon.hpp"

#include <malloc.h>
#include <signal.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <thread>

#include "bytewrist/can/interface_lock.hpp"
#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/control/temperature_watch.hpp"
#include "bytewrist/daemon/dump_writer.hpp"
#include "bytewrist/daemon/fault_archive.hpp"
#include "bytewrist/daemon/interface_wait.hpp"
#include "bytewrist/daemon/request_handler.hpp"
#include "bytewrist/daemon/startup.hpp"
#include "bytewrist/daemon/status.hpp"
#include "bytewrist/daemon/thread_stack.hpp"
#include "bytewrist/daemon/watchdog_rule.hpp"
#include "bytewrist/ipc/server.hpp"
#include "bytewrist/loop/assembly.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/setup.hpp"
#include "bytewrist/rt/stop_signals.hpp"
#include "thread_stacks.hpp"

namespace bytewrist::daemon {

namespace {

// journald adds its own timestamps and takes the level from an sd-daemon "<N>" prefix.
void set_up_logging(const std::string& level) {
  auto logger = spdlog::stderr_logger_mt("bytewristd");
  if (std::getenv("JOURNAL_STREAM") != nullptr) {
    logger->set_pattern("%v");
  } else {
    logger->set_pattern("%Y-%m-%d %H:%M:%S.%e bytewristd %l: %v");
  }
  logger->set_level(spdlog::level::from_str(level));
  spdlog::set_default_logger(logger);
}

// sd-daemon priority prefixes for the journal; empty when not run by systemd.
const char* journal_prefix(spdlog::level::level_enum level) {
  if (std::getenv("JOURNAL_STREAM") == nullptr) return "";
  switch (level) {
    case spdlog::level::critical:
    case spdlog::level::err:
      return SD_ERR;
    case spdlog::level::warn:
      return SD_WARNING;
    case spdlog::level::info:
      return SD_INFO;
    default:
      return SD_DEBUG;
  }
}

template <class... Args>
void log(spdlog::level::level_enum level, fmt::format_string<Args...> format, Args&&... args) {
  spdlog::log(level, "{}{}", journal_prefix(level),
              fmt::format(format, std::forward<Args>(args)...));
}

// Off the real-time path: logs state changes and faults, takes flight-recorder dumps (the writer
// writes them), tells systemd the state, and feeds the watchdog only while the loop keeps its
// deadlines.
class ServiceMonitor {
 public:
  ServiceMonitor(const config::Config& config, loop::LoopChannels& channels,
                 loop::FlightRecorder& recorder, const FaultArchive& archive, DumpWriter& writer)
      : config_(config),
        channels_(channels),
        recorder_(recorder),
        archive_(archive),
        writer_(writer) {
    for (std::size_t i = 0; i < 3; ++i) gains_[i] = {config.motors[i].kp, config.motors[i].kd};
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0) watchdog_ns_ = static_cast<std::int64_t>(usec) * 1000;
  }

  void start() {
    thread_.emplace(kServiceMonitorStack, "bw-monitor", [this] { run(); });
  }
  void stop() {
    done_ = true;
    if (thread_) thread_->join();
    final_poll_ = true;
    poll();  // a last dump or state line
  }

 private:
  void run() {
    while (!done_) {
      poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  void poll() {
    const loop::StatusRecord s = channels_.snapshot.load();
    const std::array<int, 3> ids = loop::motor_ids(s);
    // Asked for before any snapshot showed its fault: taken here at the latest with its log line.
    if (auto samples = recorder_.take_dump()) {
      dump_path_ = archive_.next_path(std::chrono::system_clock::now());
      writer_.post(dump_path_, std::move(*samples));
    }
    if (s.fault_latched && (!fault_logged_ || s.fault.at != logged_fault_at_)) {
      log(spdlog::level::err, "fault latched: {}; all motors to damping, then stop{}",
          s.fault.describe(ids), dump_path_.empty() ? "" : "; flight recorder: " + dump_path_);
      fault_logged_ = true;
      logged_fault_at_ = s.fault.at;
      dump_path_.clear();
    }
    if (!s.fault_latched) fault_logged_ = false;
    log_stalls(s);
    log_gains(s, ids);
    log_setpoint_expiry(s);
    log_temperatures(s, ids);
    if (s.state != last_state_) {
      log(spdlog::level::info, "state {} -> {}", to_string(last_state_), to_string(s.state));
      std::string status = "STATUS=" + std::string(to_string(s.state));
      if (s.fault_latched) status += ": " + s.fault.describe(ids);
      if (control::service_started(s.state) && !ready_sent_) {
        status += "\nREADY=1";
        ready_sent_ = true;
      }
      if (control::service_stopping(s.state)) status += "\nSTOPPING=1";
      sd_notify(0, status.c_str());
      last_state_ = s.state;
    }
    watchdog(s);
  }

  // A setpoint stream that stopped within its ttl (a client that froze or lost its link): once
  // each time the wrist comes to rest for it.
  void log_setpoint_expiry(const loop::StatusRecord& s) {
    if (s.setpoint_expired && !expiry_logged_) {
      log(spdlog::level::warn,
          "setpoint expired: no newer setpoint within its ttl; the wrist comes to rest at rpy "
          "[{:.4f}, {:.4f}, {:.4f}] until the next set or trajectory",
          s.rpy_goal[0], s.rpy_goal[1], s.rpy_goal[2]);
    }
    expiry_logged_ = s.setpoint_expired;
  }

  // The loop's own stalls, named as such (at most once a second): the motors are not at fault.
  void log_stalls(const loop::StatusRecord& s) {
    if (s.loop.stalls == stalls_logged_) return;
    const std::int64_t now = to_ns(rt::now());
    if (!final_poll_ && stalls_logged_ != 0 && now - stalls_logged_at_ns_ < 1'000'000'000) return;
    log(spdlog::level::warn,
        "the control loop was not run for a period or more {} time(s) since the last report "
        "(longest so far {:.1f} ms): a stall of this process or the host, not of the motors",
        s.loop.stalls - stalls_logged_, s.loop.longest_stall_ms);
    stalls_logged_ = s.loop.stalls;
    stalls_logged_at_ns_ = now;
  }

  void watchdog(const loop::StatusRecord& s) {
    if (watchdog_ns_ <= 0) return;
    const LoopSample now{to_ns(rt::now()), s.loop.cycles, s.loop.overruns};
    if (last_check_ && now.at_ns - last_check_->at_ns < watchdog_ns_ / 2) return;
    const WatchdogDecision decision = decide_watchdog(last_check_, now, config_.loop.rate_hz);
    if (decision.feed()) sd_notify(0, "WATCHDOG=1");
    log_watchdog_change(decision);
    last_check_ = now;
  }

  // Once per change, not every check: why the watchdog stopped being fed, and when it is again.
  void log_watchdog_change(const WatchdogDecision& decision) {
    const WatchdogVerdict was = last_verdict_;
    last_verdict_ = decision.verdict;
    if (decision.verdict == was || decision.verdict == WatchdogVerdict::first_check) return;
    if (decision.feed()) {
      if (was != WatchdogVerdict::first_check) log(spdlog::level::info, "watchdog fed again");
      return;
    }
    log(spdlog::level::warn,
        "watchdog not fed: {} ({} cycles, {} overruns since the last check; {:.0f} expected)",
        describe(decision.verdict), decision.cycles, decision.overruns, decision.expected_cycles);
  }

  const config::Config& config_;
  // Run-time gains, logged here off the loop once it has applied them.
  void log_gains(const loop::StatusRecord& s, const std::array<int, 3>& ids) {
    if (s.gains_applied == gains_logged_) return;
    gains_logged_ = s.gains_applied;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::array<double, 2> now{s.motors[i].kp, s.motors[i].kd};
      if (now == gains_[i]) continue;
      log(spdlog::level::info, "motor {} (id {}) gains now kp {}, kd {} (were kp {}, kd {})", i + 1,
          ids[i], now[0], now[1], gains_[i][0], gains_[i][1]);
      gains_[i] = now;
    }
  }

  // Each motor's crossing of limits.temperature_warning, one line each way (the flag's hysteresis
  // keeps a temperature hovering at the threshold from repeating them).
  void log_temperatures(const loop::StatusRecord& s, const std::array<int, 3>& ids) {
    for (std::size_t i = 0; i < 3; ++i) {
      const loop::MotorRecord& m = s.motors[i];
      if (m.temperature_warning == temperature_warned_[i]) continue;
      temperature_warned_[i] = m.temperature_warning;
      if (m.temperature_warning) {
        log(spdlog::level::warn,
            "motor {} (id {}) at {:.1f} °C, at or above limits.temperature_warning {} °C; at "
            "limits.temperature_fault {} °C the wrist stops",
            i + 1, ids[i], m.temperature, s.temperature_limit_warning, s.temperature_limit_fault);
      } else {
        log(spdlog::level::info,
            "motor {} (id {}) back at {:.1f} °C, more than {} °C below "
            "limits.temperature_warning {} °C",
            i + 1, ids[i], m.temperature, control::kTemperatureHysteresis,
            s.temperature_limit_warning);
      }
    }
  }

  loop::LoopChannels& channels_;
  std::array<bool, 3> temperature_warned_{};      // each motor's warning flag as logged last
  std::array<std::array<double, 2>, 3> gains_{};  // kp, kd as logged last
  std::uint64_t gains_logged_ = 0;
  loop::FlightRecorder& recorder_;
  const FaultArchive& archive_;
  DumpWriter& writer_;
  std::string dump_path_;  // the dump taken for a fault not yet logged
  std::optional<SizedThread> thread_;
  std::atomic<bool> done_{false};
  control::DaemonState last_state_ = control::DaemonState::starting;
  bool ready_sent_ = false;
  bool fault_logged_ = false;
  bool expiry_logged_ = false;
  bool final_poll_ = false;  // the last poll at stop logs what the rate limit held back
  std::uint64_t stalls_logged_ = 0;
  std::int64_t stalls_logged_at_ns_ = 0;
  MonotonicTime logged_fault_at_{};
  std::int64_t watchdog_ns_ = 0;
  std::optional<LoopSample> last_check_;
  WatchdogVerdict last_verdict_ = WatchdogVerdict::first_check;
};

// SIGTERM/SIGINT, blocked in every thread, are taken here and turned into a shutdown request.
class SignalWatcher {
 public:
  explicit SignalWatcher(std::atomic<bool>& shutdown) : shutdown_(shutdown) {}
  ~SignalWatcher() {
    done_ = true;
    thread_.join();
  }

 private:
  void run() {
    const sigset_t set = rt::stop_signals();
    const timespec tick{0, 50'000'000};
    while (!done_) {
      const int signal = sigtimedwait(&set, nullptr, &tick);
      if (signal == SIGTERM || signal == SIGINT) {
        log(spdlog::level::info, "{} received: ramping to hold and stopping the motors",
            signal == SIGTERM ? "SIGTERM" : "SIGINT");
        shutdown_ = true;
      }
    }
  }

  std::atomic<bool>& shutdown_;
  std::atomic<bool> done_{false};
  SizedThread thread_{kSignalWatcherStack, "bw-signals",
                      [this] { run(); }};  // last: it uses the members above
};

void report_dump(const DumpWriter::Outcome& outcome) {
  if (outcome.dropped) {
    log(spdlog::level::warn, "flight recorder: {} not written: two dumps were still waiting",
        outcome.path);
  } else if (outcome.error) {
    log(spdlog::level::warn, "flight recorder: {}", outcome.error->message());
  } else {
    log(spdlog::level::info, "flight recorder written to {}", outcome.path);
  }
  for (const std::string& old : outcome.removed) {
    log(spdlog::level::info, "flight recorder: removed the older dump {}", old);
  }
}

void block_signals() {
  const sigset_t set = rt::stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

// Before any thread starts. With memory locked, every thread's stack and malloc arena is faulted
// in and locked whole: one arena for the process instead of one per thread (64 MB reserved each;
// the loop does not allocate once running, so it never waits for the arena's lock), and a small
// default stack for the threads started outside this file (the socket server's).
//
// A trajectory request (up to 512 KiB of JSON, its parsed tree, its points) is parsed on the socket
// thread. Memory new to the process is faulted in and locked at first touch, and where the kernel
// cannot preempt that (user-mode Linux: the loop was seen stalled 40-50 ms at each request) it
// stalls the loop. So the heap keeps what requests need: grown once here, before the memory is
// locked, and neither trimmed nor bypassed by mmap for large blocks afterwards.
void size_thread_memory() {
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kRequestHeap));
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(2 * kRequestHeap));
  if (void* heap = std::malloc(kRequestHeap)) {
    std::memset(heap, 0, kRequestHeap);  // touched: resident when mlockall locks what is there
    std::free(heap);
  }
  set_default_thread_stack(kDefaultStack);
}

}  // namespace

int run_daemon(const DaemonOptions& options) {
  block_signals();
  size_thread_memory();
  auto loaded = config::load_config_file(options.config_path);
  if (!loaded) {
    set_up_logging("info");
    log(spdlog::level::err, "config {}: {}", options.config_path, loaded.error().what());
    return kExitConfig;
  }
  config::Config config = *loaded;
  if (options.socket_path) config.ipc.socket = *options.socket_path;
  set_up_logging(config.log_level);

  const std::array<int, 3> ids = config::motor_ids(config);
  const double wait = config.can.wait_for_interface;
  auto opened = open_bus_when_up(
      config.can.interface, can::robstride_controller_filters(config.can.host_id, ids), wait,
      [&](const std::string& what) {
        log(spdlog::level::warn, "waiting up to {} s for the CAN bus: {}", wait, what);
        sd_notifyf(0, "STATUS=waiting up to %g s for CAN interface %s: %s", wait,
                   config.can.interface.c_str(), what.c_str());
      });
  if (!opened) {
    if (opened.error().kind == InterfaceWaitError::Kind::stopped) {
      log(spdlog::level::info, "{}", opened.error().message);
      return kExitOk;
    }
    log(spdlog::level::err, "cannot open the CAN bus: {}", opened.error().message);
    sd_notifyf(0, "STATUS=cannot open the CAN bus: %s", opened.error().message.c_str());
    return kExitUnavailable;
  }
  can::CanBus* const bus = opened->get();
  if (config.can.local_frames == "foreign") bus->distrust_local_frames();
  // The bus verbs of bytewristctl look for this lock and refuse while it is held.
  auto interface_lock = can::InterfaceLock::acquire(
      config.can.interface, {::getpid(), config.ipc.socket, options.config_path, {}});
  if (!interface_lock) log(spdlog::level::warn, "{}", interface_lock.error());
  auto assembled = loop::assemble(config, *bus);
  if (!assembled) {
    log(spdlog::level::err, "config {}: {}", options.config_path, assembled.error().message());
    return kExitConfig;
  }
  loop::Assembly& wrist = **assembled;
  sd_notify(0, "STATUS=starting: finding the motors");
  log(spdlog::level::info, "starting on {}: motors {}, {}, {} at {} Hz", config.can.interface,
      ids[0], ids[1], ids[2], config.loop.rate_hz);
  auto started = start_up_motors(*bus, config, wrist.controller);
  if (!started) {
    const std::string why = started.error().message();
    log(spdlog::level::err, "start-up refused: {}", why);
    sd_notifyf(0, "STATUS=start-up refused: %s", why.c_str());
    return kExitFailure;
  }
  for (const StartedMotor& m : started->motors) {
    log(spdlog::level::info, "motor id {}: run_mode was {}, now 0; position {:.4f} rad", m.id,
        m.run_mode_before, m.position);
  }
  log(spdlog::level::info, "measured pose rpy [{:.4f}, {:.4f}, {:.4f}]; canTimeout {} ticks",
      started->rpy[0], started->rpy[1], started->rpy[2],
      robstride::can_timeout_ticks(config.timeouts.motor_can_timeout));

  loop::LoopChannels& channels = wrist.channels;
  loop::ControlLoop& control_loop = wrist.loop;

  std::atomic<bool> realtime{false};
  LoopRequestHandler handler(channels, wrist.controller.workspace(), realtime,
                             LoopRequestHandler::kAnswerTimeoutMs, LoopRequestHandler::kPlanWaitMs,
                             config::gain_bounds(config));
  ipc::ServerOptions server_options;
  server_options.path = config.ipc.socket;
  server_options.mode = config.ipc.mode;
  server_options.group = config.ipc.group;
  server_options.max_clients = config.ipc.max_clients;
  auto server = ipc::Server::start(server_options, handler);
  if (!server) {
    log(spdlog::level::err, "cannot serve {}: {}", config.ipc.socket, server.error().message());
    return kExitUnavailable;
  }
  log(spdlog::level::info, "listening on {}", config.ipc.socket);

  const FaultArchive archive(config.recorder.path, std::getenv("STATE_DIRECTORY"),
                             static_cast<std::size_t>(config.recorder.keep));
  DumpWriter dumps(archive, report_dump, kDumpWriterStack);
  handler.show_dumps(&dumps);
  ServiceMonitor monitor(config, channels, wrist.recorder, archive, dumps);
  monitor.start();
  SignalWatcher signals(channels.shutdown);

  SizedThread loop_thread(kLoopStack, "bw-loop", [&] {
    prefault_stack();  // resident before the first cycle, whether or not memory is locked
    const rt::RtOutcome rt = rt::apply_rt_setup(loop::loop_rt_request(config));
    for (const std::string& warning : rt.warnings) log(spdlog::level::warn, "{}", warning);
    realtime = rt.fifo;
    // The feedback ages start here, after the (possibly slow) memory locking.
    control_loop.begin(rt::now());
    control_loop.run();
  });
  if (config.enable_on_start) {
    for (int i = 0; i < 500 && !control::service_started(channels.snapshot.load().state); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto result = channels.requests.submit(control::Request::enable, 5000);
    if (!result || result->verdict == control::Verdict::refused) {
      log(spdlog::level::err, "enable_on_start: the loop refused to enable");
    }
  }
  loop_thread.join();
  (*server)->stop();
  monitor.stop();
  if (!control_loop.stopped_cleanly()) {
    std::string which;
    for (int i = 0; i < 3; ++i) {
      if (control_loop.observations()[i].mode == robstride::MotorMode::run ||
          control_loop.observations()[i].misses_in_a_row > 0) {
        which += (which.empty() ? "" : ", ") + std::string("motor ") + std::to_string(i + 1) +
                 " (id " + std::to_string(ids[i]) + ")";
      }
    }
    log(spdlog::level::err, "shutdown: no reset status confirmed the stop of {}",
        which.empty() ? std::string("every motor") : which);
    return kExitStopUnconfirmed;
  }
  log(spdlog::level::info, "all motors stopped; exiting");
  return kExitOk;
}

}  // namespace bytewrist::daemon
