// The RobStride models: their private-protocol scaling ranges (docs/robstride-protocol.md §5,
// manual values) and the drive's own over-temperature threshold (§7). The protocol is the same for
// every model; only these figures differ.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::robstride {

// Full-scale ranges of the 16-bit fields of types 1, 2 and 24. Position, velocity and torque are
// symmetric (±value); the gains run from 0 to their maximum. over_temperature is the winding
// temperature at which the drive sets its own over_temperature fault (the CN manuals' default).
struct ModelRanges {
  std::string_view name;        // "RS00" ... "RS06", "EL05"
  double position = 0;          // rad
  double velocity = 0;          // rad/s
  double torque = 0;            // N·m
  double kp_max = 0;            // N·m/rad
  double kd_max = 0;            // N·m·s/rad
  double over_temperature = 0;  // °C

  friend bool operator==(const ModelRanges&, const ModelRanges&) = default;
};

struct UnknownModel {
  std::string_view message() const { return "unknown RobStride model (RS00..RS06, EL05)"; }
};

// Every supported model, in name order.
std::span<const ModelRanges> all_models();

// Looks a model up by its exact name ("RS03"); anything else is UnknownModel.
Expected<ModelRanges, UnknownModel> find_model(std::string_view name);

}  // namespace bytewrist::robstride
