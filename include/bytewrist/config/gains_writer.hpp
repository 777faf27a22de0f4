// Tuned gains written back into a wrist's config file: only the `kp` and `kd` values of each motor
// change, in place, so that the rest of the file (its comments, its layout, flow or block style)
// stays as it was. Pure: text in, text out.
#pragma once

#include <array>
#include <string>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::config {

struct Gains {
  double kp = 0, kd = 0;
};

struct GainsWriteError {
  std::string key;      // "motors[1].kp", or "" for the file as a whole
  std::string message;  // e.g. "not found: the file must give each motor's kp and kd"
  std::string what() const { return key.empty() ? message : key + ": " + message; }
};

// `yaml_text` with motors[i].kp and motors[i].kd replaced by `gains[i]`; the result reads back as
// a config with those gains (checked), else the error says what stopped it.
Expected<std::string, GainsWriteError> write_gains(const std::string& yaml_text,
                                                   const std::array<Gains, 3>& gains);

}  // namespace bytewrist::config
