// Per-model ranges of the RobStride operation-control frame (protocol spec section 5) that bound
// the configured gains and zero offsets.
#pragma once

#include <string>

namespace bytewrist::config_detail {

struct ModelGainLimits {
  const char* name;
  double position_range;  // rad, symmetric
  double kp_max;          // N·m/rad
  double kd_max;          // N·m·s/rad
};

// nullptr for a name that is not one of RS00..RS06, EL05.
const ModelGainLimits* find_model(const std::string& name);

}  // namespace bytewrist::config_detail
