#include "bringup_reads.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/control/controller.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "default_paths.hpp"

namespace bytewrist::ctl {

namespace rs = robstride;

config::Config load_config_or_throw(const CommonOptions& common) {
  const std::string path = config_path(common);
  auto config = config::load_config_file(path);
  if (!config) throw VerbError(kExitConfig, path + ": " + config.error().what());
  return *config;
}

nlohmann::json status_json(const rs::Feedback& status) {
  return {{"id", status.motor},
          {"found", true},
          {"mode", std::string(rs::mode_name(status.mode))},
          {"position", status.position},
          {"velocity", status.velocity},
          {"torque", status.torque},
          {"temperature", status.temperature},
          {"faults", fault_names(status.faults)}};
}

std::string status_text(const rs::Feedback& status) {
  const nlohmann::json faults = fault_names(status.faults);
  char text[200];
  std::snprintf(text, sizeof text,
                "position %.4f rad, velocity %.3f rad/s, mode %s, faults %s, %.1f °C",
                status.position, status.velocity, std::string(rs::mode_name(status.mode)).c_str(),
                faults.empty() ? "none" : faults.dump().c_str(), status.temperature);
  return text;
}

PoseReading pose_of(const config::Config& config, const std::vector<rs::Feedback>& status) {
  PoseReading reading;
  auto controller = control::Controller::create(config::controller_settings(config));
  if (!controller) {
    reading.text = "pose: the config's geometry gives no controller";
    reading.json = {{"pose", nullptr}, {"error", reading.text}};
    return reading;
  }
  const Eigen::Vector3d positions(status[0].position, status[1].position, status[2].position);
  auto pose = controller->measure(positions);
  if (!pose) {
    reading.text = "pose: implausible (" + pose.error().message() +
                   "): the zero offsets do not match these positions";
    reading.json = {{"pose", nullptr}, {"error", pose.error().message()}};
    return reading;
  }
  const auto& rpy = pose->fk.rpy;
  reading.plausible = true;
  char text[160];
  std::snprintf(text, sizeof text, "pose: rpy [%.4f, %.4f, %.4f] rad", rpy[0], rpy[1], rpy[2]);
  reading.text = text;
  reading.json = {{"rpy", {rpy[0], rpy[1], rpy[2]}},
                  {"theta", {pose->theta[0], pose->theta[1], pose->theta[2]}}};
  return reading;
}

std::optional<std::string> read_version(MotorTalk& talk, rs::MotorId motor) {
  const auto stopped = talk.stopped_status(motor);
  if (!stopped || stopped->mode == rs::MotorMode::run) return std::nullopt;
  const auto answer =
      talk.ask<rs::FirmwareVersion>(rs::encode_firmware_version_request(talk.host(), motor), motor);
  if (!answer) return std::nullopt;
  const auto& v = answer->version;
  return std::to_string(v[0]) + "." + std::to_string(v[1]) + "." + std::to_string(v[2]) + "." +
         std::to_string(v[3]);
}

std::string index_text(std::uint16_t index) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", index);
  return text;
}

rs::ParamInfo param_named(const std::string& name, bool for_write) {
  std::optional<rs::ParamInfo> found;
  if (name.rfind("0x", 0) == 0 || name.rfind("0X", 0) == 0) {
    std::size_t used = 0;
    unsigned long index = 0;
    try {
      index = std::stoul(name, &used, 16);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != name.size() || index > 0xFFFF) {
      throw VerbError(kExitError, "'" + name + "' is not an index 0x0000..0xFFFF");
    }
    if (auto info = rs::find_param(static_cast<std::uint16_t>(index))) found = *info;
    for (const rs::ParamInfo& info : rs::host_tool_parameters()) {
      if (info.index == index) found = info;
    }
  } else {
    if (auto info = rs::find_param(std::string_view(name))) found = *info;
    for (const rs::ParamInfo& info : rs::host_tool_parameters()) {
      if (info.name == name) found = info;
    }
  }
  if (!found) {
    throw VerbError(kExitError, "unknown parameter '" + name +
                                    "' (names and indices: docs/robstride-protocol.md)");
  }
  if (for_write && (found->access == rs::ParamAccess::read_only || found->index < 0x7000)) {
    throw VerbError(kExitError, std::string(found->name) + " (" + index_text(found->index) +
                                    ") is read-only: not written");
  }
  return *found;
}

std::string param_value_text(const rs::ParamInfo& info, const rs::ParamBytes& raw) {
  return std::visit(
      [](auto v) -> std::string {
        if constexpr (std::is_same_v<decltype(v), float>) {
          if (!std::isfinite(v)) return "null";
          char text[32];
          std::snprintf(text, sizeof text, "%.9g", static_cast<double>(v));
          return text;
        } else {
          return std::to_string(static_cast<long long>(v));
        }
      },
      rs::decode_param_value(info.type, raw));
}

rs::ParamValue parse_param_value(const rs::ParamInfo& info, const std::string& text) {
  const std::string bad = "'" + text + "' is not a " + std::string(rs::type_name(info.type)) +
                          " value for " + std::string(info.name);
  std::size_t used = 0;
  try {
    if (info.type == rs::ParamType::float32) {
      const double value = std::stod(text, &used);
      if (used != text.size() || !std::isfinite(value) ||
          std::abs(value) > std::numeric_limits<float>::max()) {
        throw VerbError(kExitError, bad);
      }
      return static_cast<float>(value);
    }
    const long long value = std::stoll(text, &used, 0);
    if (used != text.size()) throw VerbError(kExitError, bad);
    const auto within = [&](long long lo, long long hi) {
      if (value < lo || value > hi) throw VerbError(kExitError, bad + " (out of range)");
    };
    switch (info.type) {
      case rs::ParamType::uint8:
        within(0, 255);
        return static_cast<std::uint8_t>(value);
      case rs::ParamType::uint16:
        within(0, 65535);
        return static_cast<std::uint16_t>(value);
      case rs::ParamType::uint32:
        within(0, 4294967295LL);
        return static_cast<std::uint32_t>(value);
      case rs::ParamType::int16:
        within(-32768, 32767);
        return static_cast<std::int16_t>(value);
      case rs::ParamType::float32:
        break;
    }
  } catch (const std::logic_error&) {
    throw VerbError(kExitError, bad);
  }
  throw VerbError(kExitError, bad);
}

}  // namespace bytewrist::ctl
