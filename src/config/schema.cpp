// The table of every configuration key: path, member, rules with their messages, doc.
#include "bytewrist/config/schema.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include "bytewrist/robstride/interface_address.hpp"
#include "bytewrist/robstride/params.hpp"

namespace bytewrist::config::schema {
namespace {

// `(owner.*m1).*m2 ...`: the member a chain of member pointers names, from Config or MotorConfig.
template <auto... members>
struct Member {
  template <class Owner>
  static auto& of(Owner& owner) {
    return (owner.*....*members);
  }
};

// The class a chain of member pointers starts from, and the type of the member it ends at.
template <auto first, auto... rest>
struct Chain {
  template <class M>
  struct ClassOf;
  template <class C, class V>
  struct ClassOf<V C::*> {
    using type = C;
  };
  using Owner = typename ClassOf<decltype(first)>::type;
  using Value = std::remove_cvref_t<decltype(Member<first, rest...>::of(std::declval<Owner&>()))>;
};

template <auto... members>
AnyKey<typename Chain<members...>::Owner> key(
    std::string path, std::string doc,
    std::vector<Rule<typename Chain<members...>::Value>> rules = {}, bool required = false) {
  using Owner = typename Chain<members...>::Owner;
  using T = typename Chain<members...>::Value;
  return Key<Owner, T>{std::move(path),
                       [](Owner& owner) -> T& { return Member<members...>::of(owner); },
                       [](const Owner& owner) -> const T& { return Member<members...>::of(owner); },
                       std::move(rules),
                       std::move(doc),
                       required};
}

Rule<double> positive(std::string message) {
  return {[](const double& v) { return v > 0.0; }, std::move(message)};
}

// canTimeout is a uint32 count of 50 us ticks; 0 would switch the motors' watchdog off.
constexpr double kMaxMotorCanTimeout = robstride::kMaxCanTimeoutSeconds;

Schema make_schema() {
  using C = Config;
  Schema s;
  s.keys = {
      key<&C::can, &CanConfig::interface>(
          "can.interface",
          "SocketCAN interface (can0 on the robot), or robstride-usb:DEVICE[@BAUD] for the maker's "
          "USB-CAN module",
          {{[](const std::string& v) { return robstride::parse_interface_address(v).has_value(); },
            "must be a network interface name of 1 to 15 characters (no whitespace, control "
            "characters, '/' or ':'), or robstride-usb:DEVICE[@BAUD] (e.g. "
            "robstride-usb:/dev/ttyUSB0)",
            Shown::nothing}}),
      key<&C::can, &CanConfig::host_id>(
          "can.host_id", "our node ID in the RobStride private protocol",
          {{[](const int& v) { return v >= 0 && v <= 0xFF; }, "must be 0..255 (an 8-bit node ID)"},
           // Motors answer a device-ID request with 0xFE in the host byte.
           {[](const int& v) { return v != 0xFE; },
            "0xFE is the motors' reply marker and cannot be the host ID", Shown::nothing}}),
      key<&C::can, &CanConfig::bitrate>(
          "can.bitrate", "bus rate assumed for the bus-load budget (set on the interface)",
          {{[](const int& v) { return v == 125000 || v == 250000 || v == 500000 || v == 1000000; },
            "must be one of the RobStride rates 125000, 250000, 500000, 1000000"}}),
      key<&C::can, &CanConfig::bus_share>(
          "can.bus_share",
          "the part of the bus left for this wrist: 1 alone on it, less when an arm's drives and "
          "their controller share it",
          {{[](const double& v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1]"}}),
      // The unit's TimeoutStartSec (30 s) bounds the whole start-up; the motors' part of it needs
      // a few seconds after the wait.
      // Any local account can open CAN_RAW: what another program on this computer sends is no
      // drive's word unless the owner says so (docs/SAFETY.md, "Who can reach the bus").
      key<&C::can, &CanConfig::local_frames>(
          "can.local_frames",
          "frames other programs on this computer send: foreign (never feedback; to this wrist's "
          "motors, a foreign commander) or trusted (vcan, an emulator on this computer)",
          {{[](const std::string& v) { return v == "foreign" || v == "trusted"; },
            "must be foreign or trusted", Shown::quoted}}),
      key<&C::can, &CanConfig::wait_for_interface>(
          "can.wait_for_interface",
          "how long start-up waits for the interface to exist and be up (s; 0: not at all)",
          {{[](const double& v) { return v >= 0.0 && v <= 25.0; },
            "must be 0 to 25 (s): the service's TimeoutStartSec=30s bounds the whole start-up"}}),
      key<&C::geometry, &kinematics::Geometry::R1>("geometry.R1",
                                                   "radius of the driving-linkage joints (mm)",
                                                   {positive("must be a positive length (mm)")}),
      key<&C::geometry, &kinematics::Geometry::R2>("geometry.R2",
                                                   "radius of the platform joints (mm)",
                                                   {positive("must be a positive length (mm)")}),
      key<&C::geometry, &kinematics::Geometry::h>("geometry.h",
                                                  "base-to-platform centre distance (mm)",
                                                  {positive("must be a positive length (mm)")}),
      key<&C::geometry, &kinematics::Geometry::Rl>("geometry.Rl", "arc radius of the arc link (mm)",
                                                   {positive("must be a positive length (mm)")}),
      key<&C::geometry, &kinematics::Geometry::l1>("geometry.l1",
                                                   "first straight segment of the arc link (mm)",
                                                   {positive("must be a positive length (mm)")}),
      key<&C::geometry, &kinematics::Geometry::l2>("geometry.l2",
                                                   "second straight segment of the arc link (mm)",
                                                   {positive("must be a positive length (mm)")}),
      key<&C::geometry_tolerance>(
          "geometry.tolerance", "allowed error of the eq. 1 design relations (mm)",
          {{[](const double& v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1] mm"}}),
      key<&C::actuation>("actuation.matrix", "M of motor - zero_offset = direction * M * theta",
                         {{[](const Matrix3& m) {
                             for (const auto& row : m) {
                               for (double v : row) {
                                 if (!std::isfinite(v)) return false;
                               }
                             }
                             return true;
                           },
                           "must hold finite numbers", Shown::nothing}}),
      // 0.96 rad (55 deg) is beyond the paper's measured motion range; past it the links collide.
      key<&C::workspace, &WorkspaceConfig::radius>(
          "workspace.radius", "hard limit pitch^2 + roll^2 < radius^2 (rad)",
          {{[](const double& v) { return v > 0.0 && v <= 0.96; }, "must be in (0, 0.96] rad"}}),
      key<&C::workspace, &WorkspaceConfig::margin>(
          "workspace.margin", "setpoints are clamped onto radius - margin (rad)"),
      key<&C::workspace, &WorkspaceConfig::yaw_limit>(
          "workspace.yaw_limit",
          "setpoints and trajectories are clamped into |yaw| <= yaw_limit (rad)",
          {positive("must be a positive angle (rad)")}),
      key<&C::limits, &LimitsConfig::max_velocity>(
          "limits.max_velocity", "orientation-space speed limit (rad/s)",
          // Beyond this the command is a step to the drives whatever the model (the motors' own
          // ranges bound it further: validation.cpp).
          {positive("must be a positive rate (rad/s)"),
           {[](const double& v) { return v <= 20.0; }, "must be at most 20 rad/s"}}),
      key<&C::limits, &LimitsConfig::max_acceleration>(
          "limits.max_acceleration", "orientation-space acceleration limit (rad/s^2)",
          {positive("must be a positive rate (rad/s^2)"),
           {[](const double& v) { return v <= 1000.0; }, "must be at most 1000 rad/s^2"}}),
      // Wide enough for the lag of a motor at the rate limit, a stall's catching up and the
      // emulator's friction; narrow enough that a jammed linkage is caught before its drive has
      // pushed at its peak torque for long (kp 20 N*m/rad: 0.3 rad asks 6 N*m, past an RS05's 5.5).
      key<&C::limits, &LimitsConfig::following_window>(
          "limits.following_window",
          "a motor this far from its command (rad) for longer than following_time is not following",
          {{[](const double& v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1] rad"}}),
      key<&C::limits, &LimitsConfig::following_time>(
          "limits.following_time",
          "how long a motor may stay beyond following_window before following_error latches (s)",
          {{[](const double& v) { return v > 0.0 && v <= 2.0; }, "must be in (0, 2] s"}}),
      // Below the drives' own thresholds (checked with the models: validation.cpp): a wrist in a
      // cabinet or a glove box is stopped while its drives are still well inside their range.
      key<&C::limits, &LimitsConfig::temperature_warning>(
          "limits.temperature_warning",
          "a motor at or above this (°C) is flagged in status and logged; below temperature_fault",
          {positive("must be a positive temperature (°C)")}),
      key<&C::limits, &LimitsConfig::temperature_fault>(
          "limits.temperature_fault",
          "a motor at or above this (°C) latches motor_overheated; below the drive's own "
          "over-temperature threshold",
          {positive("must be a positive temperature (°C)")}),
      key<&C::control, &ControlConfig::velocity_feedforward>(
          "control.velocity_feedforward", "send the shaped pose's rate as the velocity target"),
      // Tuning by hand may soften or stiffen a commissioned wrist, never make it limp (a factor
      // keeps kp above 0) nor many times stiffer than commissioned.
      key<&C::control, &ControlConfig::tuning_factor>(
          "control.tuning_factor",
          "run-time gains stay within [kp / f, kp * f] and [kd / f, kd * f] of each motor's",
          {{[](const double& v) { return v >= 1.0 && v <= 10.0; },
            "must be in [1, 10]: run-time gains stay within this factor of the configured ones "
            "(1: none but those)"}}),
      key<&C::loop, &LoopConfig::rate_hz>(
          "loop.rate_hz", "control rate (Hz)",
          {{[](const double& v) { return v >= 50.0 && v <= 2000.0; }, "must be in [50, 2000] Hz"}}),
      key<&C::loop, &LoopConfig::rt_priority>(
          "loop.rt_priority", "SCHED_FIFO priority of the loop; 0 = normal scheduling",
          {{[](const int& v) { return v >= 0 && v <= 99; },
            "must be a SCHED_FIFO priority 0..99 (0 = normal scheduling)"}}),
      key<&C::loop, &LoopConfig::cpu>("loop.cpu",
                                      "CPU the loop thread is pinned to; -1 = no pinning",
                                      {{[](const int& v) { return v >= -1 && v < 1024; },
                                        "must be a CPU number 0..1023 or -1 (no pinning)"}}),
      key<&C::loop, &LoopConfig::lock_memory>("loop.lock_memory",
                                              "mlockall so the loop never page-faults"),
      // Longer, a motor that stopped answering goes unnoticed while the other two drive the
      // wrist against it.
      key<&C::timeouts, &TimeoutsConfig::feedback>(
          "timeouts.feedback", "a motor silent this long latches a fault (s)",
          {{[](const double& v) { return v <= 0.5; },
            "must be at most 0.5 s: longer leaves a silent motor unnoticed while the others "
            "drive the wrist"}}),
      key<&C::timeouts, &TimeoutsConfig::setpoint_stale>(
          "timeouts.setpoint_stale", "an older setpoint is reported stale; the pose is held (s)",
          {positive("must be positive (s)"),
           {[](const double& v) { return v <= 60.0; }, "must be at most 60 s"}}),
      key<&C::timeouts, &TimeoutsConfig::motor_can_timeout>(
          "timeouts.motor_can_timeout", "the motors' own canTimeout: a dead daemon stops them (s)",
          {positive("must be positive: 0 disables the motors' own watchdog"),
           {[](const double& v) { return v <= kMaxMotorCanTimeout; },
            "must fit the motors' uint32 count of 50 us (at most " +
                value_text(kMaxMotorCanTimeout) + " s)"}}),
      key<&C::timeouts, &TimeoutsConfig::startup>(
          "timeouts.startup", "how long start-up waits for each motor's answers (s)",
          // The service's TimeoutStartSec=30s bounds the whole start-up (several waits of this).
          {positive("must be positive (s)"),
           {[](const double& v) { return v <= 2.0; },
            "must be at most 2 s: the service's TimeoutStartSec=30s bounds the whole start-up"}}),
      // Long enough for the wrist to settle in the drives' damping; short enough that a disable
      // is done within a few seconds (a shutdown's ramp is bounded likewise).
      key<&C::timeouts, &TimeoutsConfig::disable_damping>(
          "timeouts.disable_damping",
          "after a disable has come to rest, the drives hold with damping this long (s)",
          {{[](const double& v) { return v >= 0.0 && v <= 5.0; }, "must be in [0, 5] s"}}),
      // sockaddr_un.sun_path holds 108 bytes including the terminating NUL.
      key<&C::ipc, &IpcConfig::socket>(
          "ipc.socket", "path of the Unix socket",
          {{[](const std::string& v) { return !v.empty() && v.size() <= 107; },
            "must be a socket path of 1 to 107 characters", Shown::nothing}}),
      // Bits for others would let every local account command the wrist.
      key<&C::ipc, &IpcConfig::mode>(
          "ipc.mode", "socket file mode (octal, as for chmod)",
          {{[](const unsigned& v) { return v <= 0777; }, "must be a file mode in 0..0777",
            Shown::nothing},
           {[](const unsigned& v) { return (v & 0007u) == 0; },
            "must give others no access (0..0770): anyone who can open the socket commands the "
            "wrist",
            Shown::nothing}}),
      key<&C::ipc, &IpcConfig::group>("ipc.group", "socket file group; \"\" = the daemon's own"),
      key<&C::ipc, &IpcConfig::max_clients>(
          "ipc.max_clients", "clients served at once",
          {{[](const int& v) { return v >= 1 && v <= 4096; }, "must be in 1..4096"}}),
      key<&C::recorder, &RecorderConfig::path>(
          "recorder.path",
          "flight-recorder dumps: each fault's beside this path, named for its time (relative: in "
          "the service's state directory)",
          {{[](const std::string& v) { return !v.empty() && v.back() != '/'; }, "must name a file",
            Shown::nothing}}),
      key<&C::recorder, &RecorderConfig::seconds>(
          "recorder.seconds", "history the ring buffer keeps (s)",
          {{[](const double& v) { return v > 0.0 && v <= 600.0; }, "must be in (0, 600] s"}}),
      // Old dumps are removed as new ones come: a fault repeated for days does not fill the disk.
      key<&C::recorder, &RecorderConfig::keep>(
          "recorder.keep", "the newest flight-recorder dumps kept",
          {{[](const int& v) { return v >= 1 && v <= 1000; }, "must be in 1..1000"}}),
      key<&C::log_level>("log_level", "trace, debug, info, warn or error",
                         {{[](const std::string& v) {
                             return v == "trace" || v == "debug" || v == "info" || v == "warn" ||
                                    v == "error";
                           },
                           "must be one of trace, debug, info, warn, error", Shown::quoted}}),
      key<&C::enable_on_start>("enable_on_start", "enable the motors as soon as start-up succeeds"),
  };
  // The model, the offset and the gains are checked against each other (the model's ranges).
  s.motor_keys = {
      // The ID says which motor on the bus is which stage: never defaulted.
      key<&MotorConfig::id>(
          "id", "CAN ID of the stage's motor",
          {{[](const int& v) { return v >= 0 && v <= 127; }, "must be a motor CAN ID 0..127"}},
          true),
      key<&MotorConfig::model>("model", "RobStride model: RS00..RS06, EL05"),
      key<&MotorConfig::direction>(
          "direction", "+1 or -1: the motor's sense relative to the linkage",
          {{[](const int& v) { return v == 1 || v == -1; }, "must be 1 or -1"}}),
      key<&MotorConfig::zero_offset>("zero_offset", "motor position at the home pose (rad)"),
      // The gains are the wrist's stiffness: never defaulted (a missing Kp was a silent 0, and
      // enable gave a limp wrist), and Kp is never 0.
      key<&MotorConfig::kp>("kp", "position gain (N*m/rad)",
                            {{[](const double& v) { return v > 0.0; },
                              "must be positive: a Kp of 0 leaves the enabled wrist limp"}},
                            true),
      key<&MotorConfig::kd>("kd", "velocity gain (N*m*s/rad)", {}, true),
      // Bounded by the model's peak (checked with the model): below it, it bounds what a bad
      // command or a jammed linkage can push through the wrist.
      key<&MotorConfig::limit_torque>(
          "limit_torque",
          "torque limit written to the drive at each enable (N*m); 0: the model's peak"),
      // Not stored by default: the manuals do not say a zero survives a power cycle (some of this
      // family lose it), and trusting a moved zero drives the wrist into its linkage; an owner who
      // saved the zero and saw it survive a power cycle says true.
      key<&MotorConfig::zero_stored>(
          "zero_stored", "the drive keeps its zero across a power cycle (saved and checked)"),
  };
  return s;
}

}  // namespace

const Schema& schema() {
  static const Schema table = make_schema();
  return table;
}

}  // namespace bytewrist::config::schema
