// What the bring-up verbs and the doctor read from motors and how they say it: a motor's status,
// the pose that three positions mean, the firmware version, parameters by name or index.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bus_session.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/params.hpp"

namespace bytewrist::ctl {

config::Config load_config_or_throw(const CommonOptions& common);

nlohmann::json status_json(const robstride::Feedback& status);
std::string status_text(const robstride::Feedback& status);

// The pose of a wrist's motor positions (config order), or why there is none.
struct PoseReading {
  bool plausible = false;
  nlohmann::json json;
  std::string text;
};
PoseReading pose_of(const config::Config& config, const std::vector<robstride::Feedback>& status);

// Stops the motor (the version query shares type 4 with stop and stops a running drive), then asks
// for its firmware version: "0.5.1.0"; empty when no answer came.
std::optional<std::string> read_version(MotorTalk& talk, robstride::MotorId motor);

// A table parameter by name or 0xINDEX; for reads also the host-tool indices. `for_write` refuses
// an unknown or read-only parameter.
robstride::ParamInfo param_named(const std::string& name, bool for_write);
std::string index_text(std::uint16_t index);  // "0x7005"
// The value as JSON text (a number).
std::string param_value_text(const robstride::ParamInfo& info, const robstride::ParamBytes& raw);
robstride::ParamValue parse_param_value(const robstride::ParamInfo& info, const std::string& text);

}  // namespace bytewrist::ctl
