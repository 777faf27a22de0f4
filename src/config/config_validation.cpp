// The value rules of a Config (fail closed): each rule names the key it checks and says what is
// wrong in words an operator can act on.
#include <cmath>
#include <cstdint>
#include <string>

#include "bytewrist/config/loader.hpp"
#include "bytewrist/kinematics/geometry_validation.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/params.hpp"

namespace bytewrist::config {
namespace {

// Short, exact numbers in messages ("0.96", not "0.960000").
std::string num(double value) {
  std::string text = std::to_string(value);
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  return text;
}

ConfigError error(std::string key, std::string message) {
  return ConfigError{std::move(key), std::move(message)};
}

#define BYTEWRIST_CHECK(condition, key, message)              \
  do {                                                        \
    if (!(condition)) return unexpected(error(key, message)); \
  } while (false)

Status<ConfigError> check_can(const Config& config) {
  const CanConfig& can = config.can;
  // SocketCAN names are limited to IFNAMSIZ - 1 = 15 characters.
  BYTEWRIST_CHECK(!can.interface.empty() && can.interface.size() <= 15, "can.interface",
                  "must be a network interface name of 1 to 15 characters");
  BYTEWRIST_CHECK(can.host_id >= 0 && can.host_id <= 0xFF, "can.host_id",
                  "must be 0..255 (an 8-bit node ID), got " + std::to_string(can.host_id));
  // Motors answer a device-ID request with 0xFE in the host byte (protocol spec section 1).
  BYTEWRIST_CHECK(can.host_id != 0xFE, "can.host_id",
                  "0xFE is the motors' reply marker and cannot be the host ID");
  BYTEWRIST_CHECK(can.bitrate == 125000 || can.bitrate == 250000 || can.bitrate == 500000 ||
                      can.bitrate == 1000000,
                  "can.bitrate",
                  "must be one of the RobStride rates 125000, 250000, 500000, 1000000, got " +
                      std::to_string(can.bitrate));
  return Ok{};
}

Status<ConfigError> check_motors(const Config& config) {
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const MotorConfig& motor = config.motors[i];
    const std::string key = "motors[" + std::to_string(i) + "]";
    BYTEWRIST_CHECK(motor.id >= 0 && motor.id <= 127, key + ".id",
                    "must be a motor CAN ID 0..127, got " + std::to_string(motor.id));
    BYTEWRIST_CHECK(motor.id != config.can.host_id, key + ".id",
                    "equals can.host_id (" + std::to_string(config.can.host_id) +
                        "): replies could not be told from requests");
    for (std::size_t j = 0; j < i; ++j) {
      BYTEWRIST_CHECK(config.motors[j].id != motor.id, key + ".id",
                      "duplicates the ID " + std::to_string(motor.id) + " of motors[" +
                          std::to_string(j) + "]");
    }
    const auto model = robstride::find_model(motor.model);
    BYTEWRIST_CHECK(model.has_value(), key + ".model",
                    "unknown motor model \"" + motor.model +
                        "\" (known: RS00, RS01, RS02, RS03, RS04, RS05, RS06, EL05)");
    BYTEWRIST_CHECK(motor.direction == 1 || motor.direction == -1, key + ".direction",
                    "must be 1 or -1, got " + std::to_string(motor.direction));
    BYTEWRIST_CHECK(
        std::isfinite(motor.zero_offset) && std::abs(motor.zero_offset) <= model->position,
        key + ".zero_offset",
        "must lie within the " + motor.model + " position range of +-" + num(model->position) +
            " rad, got " + num(motor.zero_offset));
    BYTEWRIST_CHECK(std::isfinite(motor.kp) && motor.kp >= 0.0 && motor.kp <= model->kp_max,
                    key + ".kp",
                    "must be in [0, " + num(model->kp_max) + "] (the " + motor.model +
                        " Kp range), got " + num(motor.kp));
    BYTEWRIST_CHECK(std::isfinite(motor.kd) && motor.kd >= 0.0 && motor.kd <= model->kd_max,
                    key + ".kd",
                    "must be in [0, " + num(model->kd_max) + "] (the " + motor.model +
                        " Kd range), got " + num(motor.kd));
  }
  return Ok{};
}

// Positive lengths, a sane tolerance, then eq. 1 of the paper.
Status<ConfigError> check_geometry(const Config& config) {
  const kinematics::Geometry& g = config.geometry;
  const struct {
    const char* name;
    double value;
  } dimensions[] = {{"R1", g.R1}, {"R2", g.R2}, {"h", g.h},
                    {"Rl", g.Rl}, {"l1", g.l1}, {"l2", g.l2}};
  for (const auto& d : dimensions) {
    BYTEWRIST_CHECK(std::isfinite(d.value) && d.value > 0.0, std::string("geometry.") + d.name,
                    "must be a positive length (mm), got " + num(d.value));
  }
  BYTEWRIST_CHECK(std::isfinite(config.geometry_tolerance) && config.geometry_tolerance > 0.0 &&
                      config.geometry_tolerance <= 1.0,
                  "geometry.tolerance",
                  "must be in (0, 1] mm, got " + num(config.geometry_tolerance));
  // Eq. 1 itself is the kinematics core's check: the model and the config agree by construction.
  const Status<kinematics::GeometryError> relations =
      kinematics::validate_geometry(g, config.geometry_tolerance);
  BYTEWRIST_CHECK(relations.has_value(), "geometry",
                  relations ? std::string() : "fails eq. 1: " + relations.error().message());
  return Ok{};
}

Status<ConfigError> check_actuation(const Config& config) {
  const auto& m = config.actuation;
  for (const auto& row : m) {
    for (double value : row) {
      BYTEWRIST_CHECK(std::isfinite(value), "actuation.matrix", "must hold finite numbers");
    }
  }
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  // theta is recovered from the motor positions through the inverse: it must exist.
  BYTEWRIST_CHECK(std::abs(det) > 1e-9, "actuation.matrix",
                  "is singular (determinant " + num(det) +
                      "): motor positions would not "
                      "determine the linkage angles");
  return Ok{};
}

Status<ConfigError> check_motion(const Config& config) {
  const WorkspaceConfig& w = config.workspace;
  // 0.96 rad (55 deg) is beyond the paper's measured motion range; past it the links collide.
  BYTEWRIST_CHECK(std::isfinite(w.radius) && w.radius > 0.0 && w.radius <= 0.96, "workspace.radius",
                  "must be in (0, 0.96] rad, got " + num(w.radius));
  BYTEWRIST_CHECK(
      std::isfinite(w.margin) && w.margin >= 0.0 && w.margin < w.radius, "workspace.margin",
      "must be in [0, workspace.radius) = [0, " + num(w.radius) + "), got " + num(w.margin));
  const LimitsConfig& l = config.limits;
  BYTEWRIST_CHECK(std::isfinite(l.max_velocity) && l.max_velocity > 0.0, "limits.max_velocity",
                  "must be a positive rate (rad/s), got " + num(l.max_velocity));
  BYTEWRIST_CHECK(std::isfinite(l.max_acceleration) && l.max_acceleration > 0.0,
                  "limits.max_acceleration",
                  "must be a positive rate (rad/s^2), got " + num(l.max_acceleration));
  return Ok{};
}

Status<ConfigError> check_loop_and_timeouts(const Config& config) {
  const LoopConfig& loop = config.loop;
  BYTEWRIST_CHECK(std::isfinite(loop.rate_hz) && loop.rate_hz >= 50.0 && loop.rate_hz <= 2000.0,
                  "loop.rate_hz", "must be in [50, 2000] Hz, got " + num(loop.rate_hz));
  BYTEWRIST_CHECK(loop.rt_priority >= 0 && loop.rt_priority <= 99, "loop.rt_priority",
                  "must be a SCHED_FIFO priority 0..99 (0 = normal scheduling), got " +
                      std::to_string(loop.rt_priority));
  BYTEWRIST_CHECK(
      loop.cpu >= -1 && loop.cpu < 1024, "loop.cpu",
      "must be a CPU number 0..1023 or -1 (no pinning), got " + std::to_string(loop.cpu));
  const double period = 1.0 / loop.rate_hz;
  const TimeoutsConfig& t = config.timeouts;
  BYTEWRIST_CHECK(std::isfinite(t.feedback) && t.feedback >= 2.0 * period, "timeouts.feedback",
                  "must be at least 2 loop periods (" + num(2.0 * period) + " s at " +
                      num(loop.rate_hz) + " Hz), got " + num(t.feedback));
  BYTEWRIST_CHECK(std::isfinite(t.setpoint_stale) && t.setpoint_stale > 0.0,
                  "timeouts.setpoint_stale", "must be positive (s), got " + num(t.setpoint_stale));
  // canTimeout is a uint32 count of 50 us ticks; 0 would switch the motors' watchdog off.
  const double max_can_timeout = robstride::kMaxCanTimeoutSeconds;
  BYTEWRIST_CHECK(
      std::isfinite(t.motor_can_timeout) && t.motor_can_timeout > 0.0, "timeouts.motor_can_timeout",
      "must be positive: 0 disables the motors' own watchdog, got " + num(t.motor_can_timeout));
  BYTEWRIST_CHECK(t.motor_can_timeout <= max_can_timeout, "timeouts.motor_can_timeout",
                  "must fit the motors' uint32 count of 50 us (at most " + num(max_can_timeout) +
                      " s), got " + num(t.motor_can_timeout));
  // Shorter than a few periods, one late cycle would drop the motors to reset mid-motion.
  BYTEWRIST_CHECK(t.motor_can_timeout >= 5.0 * period, "timeouts.motor_can_timeout",
                  "must be at least 5 loop periods (" + num(5.0 * period) + " s at " +
                      num(loop.rate_hz) + " Hz), got " + num(t.motor_can_timeout));
  BYTEWRIST_CHECK(std::isfinite(t.startup) && t.startup > 0.0, "timeouts.startup",
                  "must be positive (s), got " + num(t.startup));
  return Ok{};
}

Status<ConfigError> check_ipc_and_rest(const Config& config) {
  const IpcConfig& ipc = config.ipc;
  // sockaddr_un.sun_path holds 108 bytes including the terminating NUL.
  BYTEWRIST_CHECK(!ipc.socket.empty() && ipc.socket.size() <= 107, "ipc.socket",
                  "must be a socket path of 1 to 107 characters");
  BYTEWRIST_CHECK(ipc.mode <= 0777, "ipc.mode", "must be a file mode in 0..0777");
  BYTEWRIST_CHECK(ipc.max_clients >= 1 && ipc.max_clients <= 4096, "ipc.max_clients",
                  "must be in 1..4096, got " + std::to_string(ipc.max_clients));
  BYTEWRIST_CHECK(!config.recorder.path.empty(), "recorder.path", "must not be empty");
  BYTEWRIST_CHECK(std::isfinite(config.recorder.seconds) && config.recorder.seconds > 0.0 &&
                      config.recorder.seconds <= 600.0,
                  "recorder.seconds", "must be in (0, 600] s, got " + num(config.recorder.seconds));
  const std::string& level = config.log_level;
  BYTEWRIST_CHECK(level == "trace" || level == "debug" || level == "info" || level == "warn" ||
                      level == "error",
                  "log_level",
                  "must be one of trace, debug, info, warn, error, got \"" + level + "\"");
  return Ok{};
}

#undef BYTEWRIST_CHECK

}  // namespace

Status<ConfigError> validate_config(const Config& config) {
  for (auto check : {check_can, check_motors, check_geometry, check_actuation, check_motion,
                     check_loop_and_timeouts, check_ipc_and_rest}) {
    Status<ConfigError> result = check(config);
    if (!result) return result;
  }
  return Ok{};
}

}  // namespace bytewrist::config
