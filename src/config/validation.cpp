// The value rules of a Config (fail closed): each key's own rules from the schema, then the named
// checks of the relations between keys. Each names the key it checks and says what is wrong in
// words an operator can act on.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/config/schema.hpp"
#include "bytewrist/kinematics/geometry_validation.hpp"
#include "bytewrist/robstride/at_packet.hpp"
#include "bytewrist/robstride/interface_address.hpp"
#include "bytewrist/robstride/models.hpp"

namespace bytewrist::config {
namespace {

using schema::AnyKey;

// "motors[1]."
std::string motor_key(std::size_t index) {
  return std::string(schema::kMotorsKey) + "[" + std::to_string(index) + "].";
}

std::string num(double value) {
  return schema::value_text(value);
}

ConfigError error(std::string key, std::string message) {
  return ConfigError{std::move(key), std::move(message)};
}

#define BYTEWRIST_CHECK(condition, key, message)              \
  do {                                                        \
    if (!(condition)) return unexpected(error(key, message)); \
  } while (false)

template <class T>
bool holds(const schema::Rule<T>& rule, const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    if (!std::isfinite(value)) return false;
  }
  return rule.holds(value);
}

template <class T>
std::string message_of(const schema::Rule<T>& rule, const T& value) {
  switch (rule.shown) {
    case schema::Shown::value:
      return rule.message + ", got " + schema::value_text(value);
    case schema::Shown::quoted:
      return rule.message + ", got \"" + schema::value_text(value) + "\"";
    case schema::Shown::nothing:
      break;
  }
  return rule.message;
}

// The schema's own rules of each key of `owner`, in the schema's order; `prefix` + the key's path
// names it.
template <class Owner>
Status<ConfigError> check_key_rules(const std::vector<AnyKey<Owner>>& keys, const Owner& owner,
                                    const std::string& prefix) {
  for (const AnyKey<Owner>& any : keys) {
    const Status<ConfigError> status = std::visit(
        [&](const auto& key) -> Status<ConfigError> {
          const auto& value = key.get(owner);
          for (const auto& rule : key.rules) {
            BYTEWRIST_CHECK(holds(rule, value), prefix + key.path, message_of(rule, value));
          }
          return Ok{};
        },
        any);
    if (!status) return status;
  }
  return Ok{};
}

Status<ConfigError> check_every_key(const Config& config) {
  const schema::Schema& schema = schema::schema();
  Status<ConfigError> status = check_key_rules(schema.keys, config, "");
  for (std::size_t i = 0; status && i < config.motors.size(); ++i) {
    status = check_key_rules(schema.motor_keys, config.motors[i], motor_key(i));
  }
  return status;
}

// Each motor is told apart on the bus by its ID: from the host's and from each other's.
Status<ConfigError> check_motor_ids_distinct(const Config& config) {
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const int id = config.motors[i].id;
    BYTEWRIST_CHECK(id != config.can.host_id, motor_key(i) + "id",
                    "equals can.host_id (" + std::to_string(config.can.host_id) +
                        "): replies could not be told from requests");
    for (std::size_t j = 0; j < i; ++j) {
      BYTEWRIST_CHECK(
          config.motors[j].id != id, motor_key(i) + "id",
          "duplicates the ID " + std::to_string(id) + " of motors[" + std::to_string(j) + "]");
    }
  }
  return Ok{};
}

// The zero offset and the gains lie within the ranges of the motor's own model.
Status<ConfigError> check_motors_within_their_models(const Config& config) {
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const MotorConfig& motor = config.motors[i];
    const std::string key = motor_key(i);
    const auto model = robstride::find_model(motor.model);
    BYTEWRIST_CHECK(model.has_value(), key + "model",
                    "unknown motor model \"" + motor.model +
                        "\" (known: RS00, RS01, RS02, RS03, RS04, RS05, RS06, EL05)");
    BYTEWRIST_CHECK(
        std::isfinite(motor.zero_offset) && std::abs(motor.zero_offset) <= model->position,
        key + "zero_offset",
        "must lie within the " + motor.model + " position range of +-" + num(model->position) +
            " rad, got " + num(motor.zero_offset));
    BYTEWRIST_CHECK(std::isfinite(motor.kp) && motor.kp >= 0.0 && motor.kp <= model->kp_max,
                    key + "kp",
                    "must be in [0, " + num(model->kp_max) + "] (the " + motor.model +
                        " Kp range), got " + num(motor.kp));
    BYTEWRIST_CHECK(std::isfinite(motor.kd) && motor.kd >= 0.0 && motor.kd <= model->kd_max,
                    key + "kd",
                    "must be in [0, " + num(model->kd_max) + "] (the " + motor.model +
                        " Kd range), got " + num(motor.kd));
    BYTEWRIST_CHECK(std::isfinite(motor.limit_torque) && motor.limit_torque >= 0.0 &&
                        motor.limit_torque <= model->torque,
                    key + "limit_torque",
                    "must be in [0, " + num(model->torque) + "] N*m (the " + motor.model +
                        " torque range; 0: its peak), got " + num(motor.limit_torque));
  }
  return Ok{};
}

// Eq. 1 of the paper. It is the kinematics core's check: the model and the config agree by
// construction.
Status<ConfigError> check_geometry_design_relations(const Config& config) {
  const Status<kinematics::GeometryError> relations =
      kinematics::validate_geometry(config.geometry, config.geometry_tolerance);
  BYTEWRIST_CHECK(relations.has_value(), "geometry",
                  relations ? std::string() : "fails eq. 1: " + relations.error().message());
  return Ok{};
}

// theta is recovered from the motor positions through the inverse: it must exist.
Status<ConfigError> check_actuation_invertible(const Config& config) {
  const auto& m = config.actuation;
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  BYTEWRIST_CHECK(std::abs(det) > 1e-9, "actuation.matrix",
                  "is singular (determinant " + num(det) +
                      "): motor positions would not "
                      "determine the linkage angles");
  return Ok{};
}

Status<ConfigError> check_margin_inside_radius(const Config& config) {
  const WorkspaceConfig& w = config.workspace;
  BYTEWRIST_CHECK(
      std::isfinite(w.margin) && w.margin >= 0.0 && w.margin < w.radius, "workspace.margin",
      "must be in [0, workspace.radius) = [0, " + num(w.radius) + "), got " + num(w.margin));
  return Ok{};
}

// A yaw turns every linkage by as much: motor i by (its actuation row's sum) x yaw (the nested
// map: stage 1's motor alone). The yaw range must keep each motor inside its position range from
// its zero (the tilt's share on top is the last guard's to catch).
Status<ConfigError> check_yaw_limit_inside_the_motors_range(const Config& config) {
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const MotorConfig& motor = config.motors[i];
    const auto model = robstride::find_model(motor.model);
    const double share = std::abs(yaw_share(config, i));
    if (!model || share == 0.0) continue;
    const double most = (model->position - std::abs(motor.zero_offset)) / share;
    BYTEWRIST_CHECK(config.workspace.yaw_limit <= most, "workspace.yaw_limit",
                    "turns " + motor_key(i).substr(0, motor_key(i).size() - 1) +
                        " beyond its position range: at most " + num(most) + " rad, got " +
                        num(config.workspace.yaw_limit));
  }
  return Ok{};
}

// Over the tilt disk a motor turns up to about 2.7 times as fast as the platform (the nested
// stages add up); a rate limit that asks more than a drive's velocity range of any motor is one the
// drive cannot follow, whose velocity targets would be clipped on the wire.
constexpr double kMotorRatePerPlatformRate = 3.0;

Status<ConfigError> check_rate_limit_within_the_motors_range(const Config& config) {
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const auto model = robstride::find_model(config.motors[i].model);
    if (!model) continue;
    const double most = model->velocity / kMotorRatePerPlatformRate;
    BYTEWRIST_CHECK(config.limits.max_velocity <= most, "limits.max_velocity",
                    "asks more of " + motor_key(i).substr(0, motor_key(i).size() - 1) + " (" +
                        config.motors[i].model + ", " + num(model->velocity) +
                        " rad/s) than it can turn: at most " + num(most) +
                        " rad/s (a motor turns up to about 2.7 times as fast as the platform), "
                        "got " +
                        num(config.limits.max_velocity));
  }
  return Ok{};
}

// The daemon's thresholds come before the drives' own: the warning before the fault, and the fault
// before any of the drives stops by itself (the drives' threshold is where they are at risk).
Status<ConfigError> check_temperature_limits(const Config& config) {
  const LimitsConfig& l = config.limits;
  BYTEWRIST_CHECK(l.temperature_warning < l.temperature_fault, "limits.temperature_warning",
                  "must be below limits.temperature_fault (" + num(l.temperature_fault) +
                      " °C), got " + num(l.temperature_warning));
  for (std::size_t i = 0; i < config.motors.size(); ++i) {
    const auto model = robstride::find_model(config.motors[i].model);
    if (!model) continue;
    BYTEWRIST_CHECK(l.temperature_fault < model->over_temperature, "limits.temperature_fault",
                    "must be below the drive's own over-temperature threshold of " +
                        motor_key(i).substr(0, motor_key(i).size() - 1) + " (" +
                        config.motors[i].model + ", " + num(model->over_temperature) +
                        " °C), so that the daemon stops the wrist first, got " +
                        num(l.temperature_fault));
  }
  return Ok{};
}

// The three frames of a cycle are not sent at once: for a moment the bus holds some motors at
// this cycle's positions and some at the last one's. The margin between the clamp circle and the
// limit covers that mix only if one cycle moves the command less than the margin.
Status<ConfigError> check_margin_covers_a_cycle(const Config& config) {
  const double step = config.limits.max_velocity / config.loop.rate_hz;
  BYTEWRIST_CHECK(config.workspace.margin >= step, "workspace.margin",
                  "must cover one cycle's motion at limits.max_velocity: at least " + num(step) +
                      " rad (" + num(config.limits.max_velocity) + " rad/s at " +
                      num(config.loop.rate_hz) + " Hz), got " + num(config.workspace.margin));
  return Ok{};
}

// The timeouts that count in loop periods.
Status<ConfigError> check_timeouts_cover_loop_periods(const Config& config) {
  const double rate = config.loop.rate_hz;
  const double period = 1.0 / rate;
  const TimeoutsConfig& t = config.timeouts;
  BYTEWRIST_CHECK(std::isfinite(t.feedback) && t.feedback >= 2.0 * period, "timeouts.feedback",
                  "must be at least 2 loop periods (" + num(2.0 * period) + " s at " + num(rate) +
                      " Hz), got " + num(t.feedback));
  // Shorter than a few periods, one late cycle would drop the motors to reset mid-motion.
  BYTEWRIST_CHECK(t.motor_can_timeout >= 5.0 * period, "timeouts.motor_can_timeout",
                  "must be at least 5 loop periods (" + num(5.0 * period) + " s at " + num(rate) +
                      " Hz), got " + num(t.motor_can_timeout));
  return Ok{};
}

// Each cycle puts a command to every motor and its reply on the bus: extended frames of 8 bytes,
// 160 bits at most with worst-case bit stuffing and the interframe space. The wrist's share of the
// bus must carry them, or commands queue behind each other and replies come a cycle late.
constexpr double kBitsPerFrame = 160.0;

Status<ConfigError> check_bus_budget(const Config& config) {
  const double frames = 2.0 * static_cast<double>(config.motors.size());
  const double load = frames * kBitsPerFrame * config.loop.rate_hz;
  const double budget = config.can.bus_share * config.can.bitrate;
  const double most = std::floor(budget / (frames * kBitsPerFrame));
  BYTEWRIST_CHECK(load <= budget, "loop.rate_hz",
                  "needs " + num(load / 1000.0) + " kbit/s of the bus (" + num(frames) +
                      " frames of up to 160 bits a cycle), more than can.bitrate " +
                      num(config.can.bitrate / 1000.0) + " kbit/s x can.bus_share " +
                      num(config.can.bus_share) + " leaves: at most " + num(most) + " Hz, got " +
                      num(config.loop.rate_hz));
  return Ok{};
}

// Over the maker's USB-CAN module every frame crosses a serial line and then waits for the USB
// delivery: a cycle's commands and their replies must make the round trip within the period, or
// the replies come a cycle late, and the motors look silent.
Status<ConfigError> check_module_carries_the_rate(const Config& config) {
  const auto address = robstride::parse_interface_address(config.can.interface);
  if (!address || address->kind != robstride::InterfaceAddress::Kind::usb_module) return Ok{};
  const int frames = static_cast<int>(config.motors.size());
  const double most = robstride::at::max_cycle_rate_hz(address->baud, frames);
  BYTEWRIST_CHECK(config.loop.rate_hz <= most, "loop.rate_hz",
                  "is more than the USB-CAN module carries at " + num(address->baud) +
                      " baud: at most " + num(std::floor(most)) + " Hz (" + std::to_string(frames) +
                      " commands and " + std::to_string(frames) +
                      " replies of 17 bytes on its serial line and up to 2 ms of USB delivery a "
                      "cycle), got " +
                      num(config.loop.rate_hz));
  return Ok{};
}

// On vcan every frame is sent by a program on this computer, the emulator's replies included:
// with local frames foreign the daemon would hear no motor at all.
Status<ConfigError> check_local_frames_on_vcan(const Config& config) {
  const bool vcan = config.can.interface.rfind("vcan", 0) == 0;
  BYTEWRIST_CHECK(!vcan || config.can.local_frames == "trusted", "can.local_frames",
                  "must be trusted on a vcan interface (" + config.can.interface +
                      "), where every frame, the motors' replies too, is sent from this computer");
  return Ok{};
}

// The recorder's ring is locked memory, a record of about 730 bytes a cycle, copied once more for
// a dump: 30000 cycles (60 s at 500 Hz) are some 22 MB, and more would let a config lock most of
// a small computer's memory.
constexpr double kMaxRecorderCycles = 30000.0;

Status<ConfigError> check_recorder_fits_in_memory(const Config& config) {
  const double cycles = config.recorder.seconds * config.loop.rate_hz;
  BYTEWRIST_CHECK(cycles <= kMaxRecorderCycles, "recorder.seconds",
                  "keeps at most " + num(kMaxRecorderCycles) + " loop cycles (" +
                      num(kMaxRecorderCycles / config.loop.rate_hz) + " s at " +
                      num(config.loop.rate_hz) + " Hz; each is locked memory), got " +
                      num(config.recorder.seconds));
  return Ok{};
}

#undef BYTEWRIST_CHECK

}  // namespace

Status<ConfigError> validate_config(const Config& config) {
  // Every key's own rules first: the relations between keys assume each value is sane.
  for (auto check :
       {check_every_key, check_motor_ids_distinct, check_motors_within_their_models,
        check_geometry_design_relations, check_actuation_invertible, check_margin_inside_radius,
        check_margin_covers_a_cycle, check_rate_limit_within_the_motors_range,
        check_yaw_limit_inside_the_motors_range, check_temperature_limits,
        check_timeouts_cover_loop_periods, check_bus_budget, check_module_carries_the_rate,
        check_recorder_fits_in_memory, check_local_frames_on_vcan}) {
    Status<ConfigError> result = check(config);
    if (!result) return result;
  }
  return Ok{};
}

}  // namespace bytewrist::config
