// bytewrist-emu --config FILE [--iface IF | --adapter-pty PATH]: one emulated RobStride motor for
// each motor of the config, on a SocketCAN interface or behind an emulated USB-CAN module (a
// pseudo-terminal linked at PATH), in the foreground until SIGTERM/SIGINT; logs to stderr. With
// --load platform the platform's inertia and weight load the motors through the config's geometry
// and actuation map.
#include <fcntl.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "adapter_loop.hpp"
#include "bytewrist/can/socketcan_bus.hpp"
#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/emu/emulator.hpp"
#include "bytewrist/emu/platform_load.hpp"
#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/robstride/interface_address.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/rt/clock.hpp"
#include "bytewrist/rt/setup.hpp"
#include "bytewrist/rt/stop_signals.hpp"
#include "bytewrist/version.hpp"
#include "drive_loop.hpp"
#include "drive_state_file.hpp"

namespace {

using bytewrist::MonotonicClock;
using bytewrist::MonotonicTime;
namespace emu = bytewrist::emu;

volatile sig_atomic_t report_requested = 0;  // SIGUSR1: log the drive loop's system calls
void on_report_signal(int) {
  report_requested = 1;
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

// "X,Y,Z" as three numbers.
std::string as_vector(const std::string& text, Eigen::Vector3d& out) {
  double x, y, z;
  char end;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &end) != 3) {
    return "'" + text + "' is not X,Y,Z";
  }
  out = {x, y, z};
  return {};
}

CLI::Option* add_vector(CLI::App& app, const std::string& name, Eigen::Vector3d& value,
                        const std::string& what) {
  return app.add_option_function<std::string>(
      name,
      [&value, name](const std::string& text) {
        if (std::string error = as_vector(text, value); !error.empty()) {
          throw CLI::ValidationError(name, error);
        }
      },
      what);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bytewrist-emu: emulated RobStride motors on a CAN interface"};
  app.set_version_flag("--version", std::string("bytewrist-emu ") + bytewrist::version::kText);
  std::string config_path;
  std::string iface;
  std::string log_level = "info";
  std::string control_path;
  std::vector<std::string> injections;
  std::uint64_t seed = 1;
  int start_id = -1;
  std::string state_path;
  emu::PhysicsParams physics;
  int rt_priority = 0;
  app.add_option("--config", config_path, "wrist configuration (motors, models, host ID)")
      ->required();
  std::string adapter_pty;
  std::uint32_t adapter_baud = bytewrist::robstride::kUsbModuleDefaultBaud;
  auto* iface_option =
      app.add_option("--iface", iface, "CAN interface (default: the config's can.interface)");
  app.add_option("--adapter-pty", adapter_pty,
                 "answer as the maker's USB-CAN module on a pseudo-terminal linked at PATH "
                 "(serial noise and an unplug are control lines: 'garbage N', 'unplug')")
      ->excludes(iface_option);
  app.add_option("--adapter-baud", adapter_baud,
                 "the module's serial baud rate (with --adapter-pty)")
      ->check(CLI::Range(1200, 4000000));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--control", control_path,
                 "FIFO to create and read fault-injection lines from at run time");
  app.add_option("--inject", injections,
                 "fault injection at start, e.g. 'silent 2', 'late 1 5ms', 'position 3 0.3'");
  app.add_option("--seed", seed, "seed of the random drops and jitter");
  app.add_option("--start-id", start_id,
                 "every drive starts at this CAN ID (127: as from the factory) unless its flash "
                 "in --state says otherwise")
      ->check(CLI::Range(0, 127));
  app.add_option("--state", state_path,
                 "file of the drives' flash (saved IDs, zeros, parameters) kept across restarts");
  // Hardware drives answer within their reply time whatever the host is doing; on a shared CPU
  // (user-mode Linux has one) the emulator stands in for them only if it runs ahead of the
  // controller under test and of its clients. It sleeps between frames, so a priority is safe.
  app.add_option("--rt-priority", rt_priority,
                 "SCHED_FIFO priority 1..99 (0: normal scheduling), ahead of the daemon's loop")
      ->check(CLI::Range(0, 99));
  double velocity_scale = 1.0;
  app.add_option("--velocity-scale", velocity_scale,
                 "the drives' velocity range as a multiple of the config model's (e.g. 0.66: an "
                 "RS05 with the Python SDK's ±33 rad/s); its frames use that range")
      ->check(CLI::Range(0.1, 10.0));
  app.add_option("--inertia", physics.inertia, "kg·m²")->check(CLI::PositiveNumber);
  app.add_option("--viscous", physics.viscous, "N·m·s/rad")->check(CLI::NonNegativeNumber);
  app.add_option("--coulomb", physics.coulomb, "N·m")->check(CLI::NonNegativeNumber);
  app.add_option("--ambient", physics.ambient, "°C");
  app.add_option("--heating", physics.heating, "°C/s per (N·m)²")->check(CLI::NonNegativeNumber);
  app.add_option("--cooling-time", physics.cooling_time, "s")->check(CLI::PositiveNumber);
  app.add_option("--over-temperature", physics.over_temperature, "°C fault threshold");
  std::string load = "none";
  emu::LoadParams load_params;
  const char* load_group = "Platform load (with --load platform)";
  app.add_option("--load", load,
                 "none: each motor a rigid inertia of its own; platform: the platform's inertia "
                 "and weight reflected onto the three motors through the config's geometry")
      ->check(CLI::IsMember({"none", "platform"}));
  app.add_option("--load-mass", load_params.mass, "kg, platform + tool (default 0.4)")
      ->check(CLI::NonNegativeNumber)
      ->group(load_group);
  add_vector(app, "--load-com", load_params.centre_of_mass,
             "X,Y,Z: m, centre of mass in the platform frame from the ball centre (default "
             "0,0,0.03)")
      ->group(load_group);
  add_vector(app, "--load-inertia", load_params.inertia,
             "XX,YY,ZZ: kg·m², principal moments about the ball centre along the platform's "
             "axes (default 6e-4,6e-4,3e-4)")
      ->group(load_group);
  add_vector(app, "--gravity", load_params.gravity,
             "X,Y,Z: m/s² in the wrist's base frame (default 0,0,-9.81: upright; e.g. "
             "-9.81,0,0 on a horizontal arm)")
      ->group(load_group);
  CLI11_PARSE(app, argc, argv);
  for (const char* option : {"--load-mass", "--load-com", "--load-inertia", "--gravity"}) {
    if (load != "platform" && app.count(option) > 0) {
      std::fprintf(stderr, "%s: needs --load platform\n", option);
      return 2;
    }
  }

  auto logger = spdlog::stderr_color_mt("bytewrist-emu");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  auto config = bytewrist::config::load_config_file(config_path);
  if (!config) {
    spdlog::error("{}: {}", config_path, config.error().what());
    return 78;
  }
  if (iface.empty() && adapter_pty.empty()) {
    // A config on the module: its device is where the emulated module goes.
    auto address = bytewrist::robstride::parse_interface_address(config->can.interface);
    if (address && address->kind == bytewrist::robstride::InterfaceAddress::Kind::usb_module) {
      adapter_pty = address->name;
      if (app.count("--adapter-baud") == 0) adapter_baud = address->baud;
    } else {
      iface = config->can.interface;
    }
  }
  for (const std::string& warning :
       bytewrist::rt::apply_rt_setup({rt_priority, -1, false}).warnings)
    spdlog::warn("{}", warning);

  std::vector<std::optional<bytewrist::emu_program::KeptDrive>> kept;
  if (!state_path.empty()) {
    auto loaded = bytewrist::emu_program::load_drive_state(state_path);
    if (!loaded) {
      spdlog::error("--state: {}", loaded.error());
      return 2;
    }
    kept = std::move(*loaded);
  }
  const MonotonicTime start = bytewrist::rt::now();
  std::vector<emu::MotorSetup> setups;
  for (const auto& motor : config->motors) {
    auto model = bytewrist::robstride::find_model(motor.model);
    if (!model) {
      spdlog::error("motor {}: {}", motor.id, model.error().message());
      return 78;
    }
    emu::MotorSetup setup;
    setup.id = static_cast<std::uint8_t>(start_id >= 0 ? start_id : motor.id);
    setup.slot = static_cast<int>(setups.size());
    if (setups.size() < kept.size() && kept[setups.size()]) {
      setup.flash = kept[setups.size()]->flash;
      setup.shaft_angle = kept[setups.size()]->shaft_angle;
      spdlog::info("drive {}: from {}: ID {}, zero at {:.4f} rad", setup.slot + 1, state_path,
                   setup.flash->id, setup.flash->zero_offset);
    }
    setup.keeps_zero = motor.zero_stored;
    setup.ranges = *model;
    setup.velocity_scale = velocity_scale;
    setup.host = static_cast<std::uint8_t>(config->can.host_id);
    setup.physics = physics;
    setup.seed = seed;
    setups.push_back(setup);
    spdlog::info("motor {} ({}), host 0x{:02X}: {}", motor.id, motor.model, config->can.host_id,
                 physics.describe());
    if (velocity_scale != 1.0) {
      spdlog::warn("motor {}: velocity range {:g} rad/s, {:g} x the {}'s", motor.id,
                   model->velocity * velocity_scale, velocity_scale, motor.model);
    }
  }
  std::optional<emu::PlatformLoad> platform_load;
  if (load == "platform") {
    auto kinematics =
        bytewrist::kinematics::Kinematics::create(config->geometry, config->geometry_tolerance);
    auto actuation = bytewrist::config::actuation_of(*config);
    if (!kinematics || !actuation) {
      spdlog::error("{}: {}", config_path,
                    !kinematics ? kinematics.error().message() : actuation.error().message());
      return 78;
    }
    auto created = emu::PlatformLoad::create(*kinematics, *actuation, load_params);
    if (!created) {
      spdlog::error("--load platform: {}", created.error().message());
      return 2;
    }
    platform_load = *created;
    spdlog::info("platform load: {}", load_params.describe());
  }
  emu::Emulator emulator =
      platform_load ? emu::Emulator(setups, start, *platform_load) : emu::Emulator(setups, start);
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

  ControlFifo control;
  if (!control_path.empty() && !control.open(control_path)) {
    spdlog::error("cannot create the control FIFO {}: {}", control_path, std::strerror(errno));
    return 1;
  }

  const bytewrist::rt::StopSignalCatcher stop;
  struct sigaction report_action {};
  report_action.sa_handler = on_report_signal;
  sigaction(SIGUSR1, &report_action, nullptr);
  sigset_t caught = bytewrist::rt::stop_signals();
  sigaddset(&caught, SIGUSR1);
  sigset_t wait_mask;
  sigprocmask(SIG_BLOCK, &caught, &wait_mask);  // delivered only inside ppoll: no lost wake-up
  sigdelset(&wait_mask, SIGTERM);
  sigdelset(&wait_mask, SIGINT);
  sigdelset(&wait_mask, SIGUSR1);

  // What each motor does, as it changes: mode and latched faults.
  struct Seen {
    bytewrist::robstride::MotorMode mode;
    std::uint8_t faults;
  };
  std::vector<Seen> seen;
  for (const auto& motor : emulator.motors()) seen.push_back({motor.mode(), motor.faults()});
  // The state file follows every save, and the shafts' angles at the end.
  std::vector<unsigned> saves(emulator.motors().size(), 0);
  const auto keep_state = [&] {
    if (state_path.empty()) return;
    if (auto saved = bytewrist::emu_program::save_drive_state(state_path, emulator.motors());
        !saved) {
      spdlog::error("--state: {}", saved.error());
    }
  };
  const auto log_changes = [&] {
    bool saved = false;
    for (std::size_t i = 0; i < saves.size(); ++i) {
      saved = saved || emulator.motors()[i].saves() != saves[i];
      saves[i] = emulator.motors()[i].saves();
    }
    if (saved) keep_state();
    for (std::size_t i = 0; i < seen.size(); ++i) {
      const auto& motor = emulator.motors()[i];
      if (motor.mode() == seen[i].mode && motor.faults() == seen[i].faults) continue;
      seen[i] = {motor.mode(), motor.faults()};
      spdlog::info("motor {}: mode {}, faults 0x{:02X}, position {:.4f} rad, {:.1f} °C", motor.id(),
                   bytewrist::robstride::mode_name(motor.mode()), motor.faults(),
                   motor.state().position, motor.state().temperature);
    }
  };

  if (!adapter_pty.empty()) {
    auto pty = bytewrist::emu_program::AdapterPty::create(adapter_pty);
    if (!pty) {
      spdlog::error("--adapter-pty {}: {}", adapter_pty, pty.error());
      return 1;
    }
    emu::UsbModuleTiming timing;
    timing.baud = adapter_baud;
    timing.can_bitrate = static_cast<std::uint32_t>(config->can.bitrate);
    spdlog::info(
        "emulating {} motor(s) behind the USB-CAN module at {} ({}, {} baud, CAN {} bit/s)",
        setups.size(), adapter_pty, pty->device(), adapter_baud, timing.can_bitrate);
    bytewrist::emu_program::AdapterLoop module(
        emulator, *pty, timing, control.fd(), [&] { return control.read_lines(); },
        [&](const std::string& line, MonotonicTime now) { apply(emulator, line, now); },
        log_changes, wait_mask, seed, start);
    module.run(stop.flag());
    spdlog::info(
        "stopping: {} frames from the host, {} replies to it, {} dropped by the module, "
        "{} bytes skipped",
        module.frames_in(), module.frames_out(), module.dropped(), module.skipped_bytes());
    keep_state();
    return 0;
  }
  bytewrist::can::SocketCanOptions options;
  options.interface = iface;
  auto bus = bytewrist::can::SocketCanBus::open(options);
  if (!bus) {
    spdlog::error("{}", bus.error().message);
    return 1;
  }
  // The kernel passes only extended frames that name one of the motors' current IDs (bits 7..0),
  // and standard ones, so that the private-protocol traffic of other nodes on a shared bus does
  // not wake the drives; refreshed when an ID changes.
  std::vector<int> filtered_ids;
  const auto filter_own_ids = [&] {
    const auto& motors = emulator.motors();
    const bool same = motors.size() == filtered_ids.size() &&
                      std::equal(motors.begin(), motors.end(), filtered_ids.begin(),
                                 [](const auto& motor, int id) { return motor.id() == id; });
    if (same) return;
    std::vector<int> ids;
    for (const auto& motor : motors) ids.push_back(motor.id());
    std::vector<bytewrist::can::CanFilter> filters;
    for (const int id : ids) filters.push_back({static_cast<std::uint32_t>(id), 0xFF, true});
    filters.push_back({0, 0, false});  // every 11-bit frame: a drive in the MIT or CANopen protocol
    if (auto set = bus->set_filters(filters); !set) {
      spdlog::warn("cannot set the receive filters: {}", std::strerror(set.error()));
      return;
    }
    filtered_ids = ids;
  };
  filter_own_ids();
  spdlog::info("emulating {} motor(s) on {}", setups.size(), iface);
  bytewrist::can::BusState last_state = bus->state();
  bytewrist::emu_program::DriveLoop drives(
      emulator, *bus, control.fd(),
      [&](MonotonicTime now) {
        for (const std::string& line : control.read_lines()) apply(emulator, line, now);
      },
      [&] {
        log_changes();
        filter_own_ids();
        if (bus->state() != last_state) {
          last_state = bus->state();
          spdlog::warn("bus state: {}", bytewrist::can::to_string(last_state));
        }
      },
      wait_mask, start);
  drives.run(stop.flag(), report_requested);
  spdlog::info("stopping: drive loop over the whole run: {}", drives.calls().describe());
  keep_state();
  if (const auto& motion = emulator.loaded_motion()) {
    spdlog::info("platform load: {} steps without a pose (motors uncoupled)",
                 motion->uncoupled_steps());
  }
  return 0;
}
