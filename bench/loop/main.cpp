// bytewrist-bench-loop: the daemon's own control loop (ControlLoop::run, the same start-up, RT
// setup and controller cycle as bytewristd) for a fixed time, enabled and following a slow circle,
// then its wake-up latency (wake − deadline) and period jitter (|period − nominal|) from the flight
// recorder's per-cycle samples, as percentiles. The bus is either the socketpair test double with
// the emulated drives of bytewrist-emu answering on the other end in a thread of this process
// (--bus socketpair, for the host), or a SocketCAN interface with bytewrist-emu running as its own
// process (--bus vcan0), or the maker's USB-CAN module (--bus robstride-usb:DEVICE, e.g. the one
// bytewrist-emu --adapter-pty emulates; --rate may then exceed what bytewristd would accept over
// it, to measure where it stops holding). A measuring program: it reports numbers, it judges none.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include "bytewrist/can/open_bus.hpp"
#include "bytewrist/can/socketpair_bus.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/daemon/startup.hpp"
#include "bytewrist/emu/emulator.hpp"
#include "bytewrist/loop/assembly.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/setup.hpp"

namespace {

using namespace bytewrist;

struct Percentiles {
  std::size_t n = 0;
  double p50 = 0, p99 = 0, max = 0;  // µs
};

// Nearest-rank percentiles, the way cyclictest's histogram reads (the first value with at least
// the rank below or at it).
Percentiles percentiles(std::vector<double> us) {
  Percentiles out;
  out.n = us.size();
  if (us.empty()) return out;
  std::sort(us.begin(), us.end());
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size())));
    return us[std::clamp<std::size_t>(k, 1, us.size()) - 1];
  };
  out.p50 = rank(0.50);
  out.p99 = rank(0.99);
  out.max = us.back();
  return out;
}

// The fake motor peer of the socketpair: bytewrist-emu's drives, driven the way its main loop
// drives them on a real bus, in a thread that ends when `stop` is set. The peer's wait has only
// millisecond resolution (poll), so a reply due sooner than that is waited for with an exact
// absolute sleep instead; frames arriving meanwhile are read right after it.
void run_peer(can::SocketPairPeer& peer, emu::Emulator& emulator, const std::atomic<bool>& stop) {
  using namespace std::chrono;
  while (!stop.load(std::memory_order_relaxed)) {
    const auto now = rt::now();
    emulator.tick(now);
    for (const auto& frame : emulator.take_due(now)) peer.inject(frame);
    while (auto frame = peer.next_sent(now)) emulator.on_frame(*frame, rt::now());
    const auto wake = emulator.next_wake(now);
    if (wake - now < milliseconds(2)) {
      rt::sleep_until(wake);
    } else if (auto frame = peer.next_sent(std::min(wake, now + milliseconds(5)))) {
      emulator.on_frame(*frame, rt::now());
    }
  }
}

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::vector<emu::MotorSetup> drive_setups(const config::Config& config) {
  std::vector<emu::MotorSetup> setups;
  for (const auto& motor : config.motors) {
    emu::MotorSetup setup;
    setup.id = static_cast<std::uint8_t>(motor.id);
    setup.ranges = *robstride::find_model(motor.model);
    setup.host = static_cast<std::uint8_t>(config.can.host_id);
    setups.push_back(setup);
  }
  return setups;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bytewrist-bench-loop: wake-up latency and period jitter of the daemon's loop"};
  std::string config_path;
  std::string bus_name = "socketpair";
  double rate = 1000.0;
  double seconds = 10.0;
  int priority = 80;
  int cpu = -1;
  double warmup = 1.0;
  double radius = 0.3, circle_period = 4.0;
  std::string samples_path;
  app.add_option("--config", config_path, "wrist configuration")->required();
  app.add_option("--bus", bus_name,
                 "socketpair (the test double, drives in-process) or an interface (interface "
                 "syntax: vcan0, robstride-usb:DEVICE)");
  app.add_option("--rate", rate, "loop rate (Hz), overrides loop.rate_hz")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--seconds", seconds, "measured time (s)")->check(CLI::PositiveNumber);
  app.add_option("--priority", priority, "SCHED_FIFO priority of the loop (0 = normal)")
      ->check(CLI::Range(0, 99));
  app.add_option("--cpu", cpu, "pin the loop to this CPU (-1 = no pinning)");
  app.add_option("--warmup", warmup, "seconds after the enable left out of the statistics");
  app.add_option("--radius", radius, "tilt of the circle the setpoints follow (rad)");
  app.add_option("--period", circle_period, "seconds per revolution of the circle");
  app.add_option("--samples", samples_path,
                 "write each cycle's wake-up latency and period jitter (µs) here");
  CLI11_PARSE(app, argc, argv);

  auto loaded = config::load_config_file(config_path);
  if (!loaded) {
    std::fprintf(stderr, "%s: %s\n", config_path.c_str(), loaded.error().what().c_str());
    return 78;
  }
  config::Config config = *loaded;
  config.loop.rate_hz = rate;
  config.loop.rt_priority = priority;
  config.loop.cpu = cpu;
  // The flight recorder keeps the whole run: the statistics are read from it.
  config.recorder.seconds = seconds + warmup + 5.0;

  // The bus: the socketpair double with the drives in a thread, or a real interface.
  std::unique_ptr<can::CanBus> bus;
  std::optional<can::SocketPairPeer> peer;
  std::optional<emu::Emulator> emulator;
  std::atomic<bool> stop_peer{false};
  std::thread peer_thread;
  if (bus_name == "socketpair") {
    auto pair = can::SocketPair::create();
    if (!pair) {
      std::fprintf(stderr, "socketpair: error %d\n", pair.error());
      return 69;
    }
    bus = std::make_unique<can::SocketPairBus>(std::move(pair->bus));
    peer.emplace(std::move(pair->peer));
    emulator.emplace(drive_setups(config), rt::now());
    // The drives are hardware on the robot, not subject to this host's scheduler: their thread
    // runs real-time too, one priority step below the loop.
    peer_thread = std::thread([&] {
      if (priority > 1) rt::apply_rt_setup(rt::RtRequest{priority - 1, -1, false});
      run_peer(*peer, *emulator, stop_peer);
    });
  } else {
    const std::array<int, 3> ids = config::motor_ids(config);
    auto opened = can::open_bus(bus_name, can::robstride_host_filters(config.can.host_id, ids));
    if (!opened) {
      std::fprintf(stderr, "cannot open %s: %s\n", bus_name.c_str(),
                   opened.error().message.c_str());
      return 69;
    }
    bus = std::move(*opened);
  }
  auto stop_peer_thread = [&] {
    stop_peer = true;
    if (peer_thread.joinable()) peer_thread.join();
  };

  auto assembled = loop::assemble(config, *bus);
  if (!assembled) {
    std::fprintf(stderr, "config: %s\n", assembled.error().message().c_str());
    stop_peer_thread();
    return 78;
  }
  loop::Assembly& wrist = **assembled;
  loop::LoopChannels& channels = wrist.channels;
  auto started = daemon::start_up_motors(*bus, config, wrist.controller);
  if (!started) {
    std::fprintf(stderr, "start-up refused: %s\n", started.error().message().c_str());
    stop_peer_thread();
    return 1;
  }

  std::atomic<bool> fifo{false};
  std::int64_t loop_cpu_ns = 0;  // written by the loop thread before it ends (read after join)
  std::thread loop_thread([&] {
    const rt::RtOutcome rt = rt::apply_rt_setup(loop::loop_rt_request(config));
    for (const std::string& warning : rt.warnings)
      std::fprintf(stderr, "rt: %s\n", warning.c_str());
    fifo = rt.fifo;
    wrist.loop.begin(rt::now());
    const std::int64_t cpu_start = thread_cpu_ns();
    wrist.loop.run();
    loop_cpu_ns = thread_cpu_ns() - cpu_start;
  });

  // Enable, then stream the circle (the socket thread's job in the daemon) at 200 setpoints/s.
  const auto enabled = channels.requests.submit(control::Request::enable, 5000);
  const bool enable_ok = enabled && enabled->verdict == control::Verdict::accepted;
  if (!enable_ok) std::fprintf(stderr, "the loop did not accept the enable\n");
  const std::int64_t t0 = to_ns(rt::now());
  const std::int64_t measure_from = t0 + static_cast<std::int64_t>(warmup * 1e9);
  const std::int64_t end = measure_from + static_cast<std::int64_t>(seconds * 1e9);
  for (std::int64_t now = t0; now < end; now = to_ns(rt::now())) {
    const double phase = 2.0 * M_PI * static_cast<double>(now - t0) / 1e9 / circle_period;
    // Start at the home pose and widen to the radius over the first second: no jump.
    const double r = radius * std::min(1.0, static_cast<double>(now - t0) / 1e9);
    channels.setpoints.write({r * std::sin(phase), r * std::cos(phase), 0.0}, from_ns(now));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const loop::StatusRecord last = channels.snapshot.load();
  channels.shutdown = true;
  loop_thread.join();
  stop_peer_thread();

  std::vector<double> late_us, jitter_us;
  const double nominal_ns = 1e9 / rate;
  for (const loop::StatusRecord& s : wrist.recorder.copy()) {
    if (to_ns(s.stamp) < measure_from || to_ns(s.stamp) >= end) continue;
    late_us.push_back(static_cast<double>(s.loop.wake_late.count()) / 1e3);
    jitter_us.push_back(std::abs(static_cast<double>(s.loop.period.count()) - nominal_ns) / 1e3);
  }
  if (!samples_path.empty()) {
    std::ofstream out(samples_path);
    for (std::size_t i = 0; i < late_us.size(); ++i)
      out << late_us[i] << ' ' << jitter_us[i] << '\n';
  }
  const Percentiles late = percentiles(late_us);
  const Percentiles jitter = percentiles(jitter_us);
  const std::string_view state = to_string(last.state);
  std::printf("bus %s rate %.0f priority %d fifo %d enabled %d state %.*s\n", bus_name.c_str(),
              rate, priority, fifo.load() ? 1 : 0, enable_ok ? 1 : 0,
              static_cast<int>(state.size()), state.data());
  if (last.fault_latched) {
    std::printf("fault %s\n", last.fault.describe(config::motor_ids(config)).c_str());
  }
  std::printf("wake_late_us n %zu p50 %.1f p99 %.1f max %.1f\n", late.n, late.p50, late.p99,
              late.max);
  std::printf("period_jitter_us n %zu p50 %.1f p99 %.1f max %.1f\n", jitter.n, jitter.p50,
              jitter.p99, jitter.max);
  std::printf("loop cycles %llu overruns %llu skipped %llu reply_misses %llu tx %llu rx %llu\n",
              static_cast<unsigned long long>(last.loop.cycles),
              static_cast<unsigned long long>(last.loop.overruns),
              static_cast<unsigned long long>(last.loop.skipped_deadlines),
              static_cast<unsigned long long>(last.bus.reply_misses),
              static_cast<unsigned long long>(last.bus.tx),
              static_cast<unsigned long long>(last.bus.rx));
  // Over the whole run (start to the end of the stop): every recorded cycle.
  const std::size_t all_cycles = wrist.recorder.size();
  std::printf("loop_cpu_us_per_cycle %.2f\n",
              all_cycles > 0
                  ? static_cast<double>(loop_cpu_ns) / 1e3 / static_cast<double>(all_cycles)
                  : 0.0);
  return late.n > 0 && enable_ok ? 0 : 1;
}
