// YAML -> Config: the structural half of loading (keys, types, shapes). The value rules live in
// config_validation.cpp so that a Config built in code can be checked the same way.
#include "bytewrist/config/loader.hpp"

#include <fstream>
#include <sstream>

#include "yaml_reader.hpp"

namespace bytewrist::config {
namespace {

using detail::fail;
using detail::MapReader;

void read_can(const YAML::Node& node, CanConfig& can) {
  const MapReader map(node, "can", {"interface", "host_id", "bitrate"});
  map.read("interface", can.interface);
  map.read("host_id", can.host_id);
  map.read("bitrate", can.bitrate);
}

void read_motors(const YAML::Node& node, std::array<MotorConfig, 3>& motors) {
  if (!node) fail("motors", "is required: one entry per stage, exactly 3 (fail closed)");
  if (!node.IsSequence()) fail("motors", "must be a list of 3 motors");
  if (node.size() != motors.size()) {
    fail("motors", "must list exactly 3 motors, got " + std::to_string(node.size()));
  }
  for (std::size_t i = 0; i < motors.size(); ++i) {
    const MapReader map(node[i], "motors[" + std::to_string(i) + "]",
                        {"id", "model", "direction", "zero_offset", "kp", "kd"});
    // The ID says which motor on the bus is which stage: never defaulted.
    if (!map.has("id")) fail(map.path_of("id"), "is required");
    MotorConfig& motor = motors[i];
    map.read("id", motor.id);
    map.read("model", motor.model);
    map.read("direction", motor.direction);
    map.read("zero_offset", motor.zero_offset);
    map.read("kp", motor.kp);
    map.read("kd", motor.kd);
  }
}

void read_geometry(const YAML::Node& node, Config& config) {
  const MapReader map(node, "geometry", {"R1", "R2", "h", "Rl", "l1", "l2", "tolerance"});
  map.read("R1", config.geometry.R1);
  map.read("R2", config.geometry.R2);
  map.read("h", config.geometry.h);
  map.read("Rl", config.geometry.Rl);
  map.read("l1", config.geometry.l1);
  map.read("l2", config.geometry.l2);
  map.read("tolerance", config.geometry_tolerance);
}

void read_actuation(const YAML::Node& node, std::array<std::array<double, 3>, 3>& matrix) {
  const MapReader map(node, "actuation", {"matrix"});
  if (!map.has("matrix")) return;
  const YAML::Node rows = map.child("matrix");
  if (!rows.IsSequence() || rows.size() != 3) fail("actuation.matrix", "must be a list of 3 rows");
  for (std::size_t r = 0; r < 3; ++r) {
    const std::string row_key = "actuation.matrix[" + std::to_string(r) + "]";
    if (!rows[r].IsSequence() || rows[r].size() != 3) fail(row_key, "must be a list of 3 numbers");
    for (std::size_t c = 0; c < 3; ++c) {
      matrix[r][c] = detail::read_double(rows[r][c], row_key + "[" + std::to_string(c) + "]");
    }
  }
}

void read_workspace(const YAML::Node& node, WorkspaceConfig& workspace) {
  const MapReader map(node, "workspace", {"radius", "margin"});
  map.read("radius", workspace.radius);
  map.read("margin", workspace.margin);
}

void read_limits(const YAML::Node& node, LimitsConfig& limits) {
  const MapReader map(node, "limits", {"max_velocity", "max_acceleration"});
  map.read("max_velocity", limits.max_velocity);
  map.read("max_acceleration", limits.max_acceleration);
}

void read_control(const YAML::Node& node, ControlConfig& control) {
  const MapReader map(node, "control", {"velocity_feedforward"});
  map.read("velocity_feedforward", control.velocity_feedforward);
}

void read_loop(const YAML::Node& node, LoopConfig& loop) {
  const MapReader map(node, "loop", {"rate_hz", "rt_priority", "cpu", "lock_memory"});
  map.read("rate_hz", loop.rate_hz);
  map.read("rt_priority", loop.rt_priority);
  map.read("cpu", loop.cpu);
  map.read("lock_memory", loop.lock_memory);
}

void read_timeouts(const YAML::Node& node, TimeoutsConfig& timeouts) {
  const MapReader map(node, "timeouts",
                      {"feedback", "setpoint_stale", "motor_can_timeout", "startup"});
  map.read("feedback", timeouts.feedback);
  map.read("setpoint_stale", timeouts.setpoint_stale);
  map.read("motor_can_timeout", timeouts.motor_can_timeout);
  map.read("startup", timeouts.startup);
}

void read_ipc(const YAML::Node& node, IpcConfig& ipc) {
  const MapReader map(node, "ipc", {"socket", "mode", "group", "max_clients"});
  map.read("socket", ipc.socket);
  map.read_octal("mode", ipc.mode);
  map.read("group", ipc.group);
  map.read("max_clients", ipc.max_clients);
}

void read_recorder(const YAML::Node& node, RecorderConfig& recorder) {
  const MapReader map(node, "recorder", {"path", "seconds"});
  map.read("path", recorder.path);
  map.read("seconds", recorder.seconds);
}

Config read_config(const YAML::Node& root) {
  Config config;
  if (!root || root.IsNull()) fail("", "the configuration is empty (motors are required)");
  const MapReader map(root, "",
                      {"can", "motors", "geometry", "actuation", "workspace", "limits", "control",
                       "loop", "timeouts", "ipc", "recorder", "log_level", "enable_on_start"});
  if (map.has("can")) read_can(map.child("can"), config.can);
  read_motors(map.child("motors"), config.motors);
  if (map.has("geometry")) read_geometry(map.child("geometry"), config);
  if (map.has("actuation")) read_actuation(map.child("actuation"), config.actuation);
  if (map.has("workspace")) read_workspace(map.child("workspace"), config.workspace);
  if (map.has("limits")) read_limits(map.child("limits"), config.limits);
  if (map.has("control")) read_control(map.child("control"), config.control);
  if (map.has("loop")) read_loop(map.child("loop"), config.loop);
  if (map.has("timeouts")) read_timeouts(map.child("timeouts"), config.timeouts);
  if (map.has("ipc")) read_ipc(map.child("ipc"), config.ipc);
  if (map.has("recorder")) read_recorder(map.child("recorder"), config.recorder);
  map.read("log_level", config.log_level);
  map.read("enable_on_start", config.enable_on_start);
  return config;
}

}  // namespace

Expected<Config, ConfigError> parse_config(const std::string& yaml_text) {
  Config config;
  try {
    config = read_config(YAML::Load(yaml_text));
  } catch (const detail::ConfigFailure& failure) {
    return unexpected(failure.error);
  } catch (const YAML::Exception& e) {
    // e.mark.line is 0-based; people count from 1.
    return unexpected(ConfigError{"", "YAML syntax error at line " +
                                          std::to_string(e.mark.line + 1) + ", column " +
                                          std::to_string(e.mark.column + 1) + ": " + e.msg});
  }
  const Status<ConfigError> valid = validate_config(config);
  if (!valid) return unexpected(valid.error());
  return config;
}

Expected<Config, ConfigError> load_config_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) return unexpected(ConfigError{"", "cannot read " + path});
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) return unexpected(ConfigError{"", "cannot read " + path});
  return parse_config(text.str());
}

}  // namespace bytewrist::config
