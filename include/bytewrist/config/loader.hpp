// Loading and validating a wrist's configuration (config/bytewrist.yaml). Fails closed: an unknown
// key, a wrong type, a non-finite number or an unsafe value is an error naming the key, never a
// silently used default. Every key is optional (the Config defaults apply) except `motors`.
#pragma once

#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/config/config.hpp"

namespace bytewrist::config {

struct ConfigError {
  std::string key;      // path of the offending key, e.g. "motors[1].kp", "loop.rate_hz"; "" = file
  std::string message;  // what is wrong with it, e.g. "600 exceeds the RS05 Kp maximum of 500"

  // "motors[1].kp: 600 exceeds the RS05 Kp maximum of 500"
  std::string what() const { return key.empty() ? message : key + ": " + message; }
};

// Parses YAML text into a validated Config.
Expected<Config, ConfigError> parse_config(const std::string& yaml_text);

// Reads a file and parses it as parse_config() does; an unreadable file is an error with key "".
Expected<Config, ConfigError> load_config_file(const std::string& path);

// The semantic checks alone (ranges, IDs, gains, timeouts, geometry, actuation), for a Config built
// in code. parse_config() runs them after reading the YAML.
Status<ConfigError> validate_config(const Config& config);

}  // namespace bytewrist::config
