// The actuation map a configuration describes: its matrix with each motor's direction and zero
// offset. One place for the daemon's controller, bytewristctl and the vcan tests' bus check
// (inline: the pure control core links the kinematics module, not the YAML loader).
#pragma once

#include "bytewrist/actuation.hpp"
#include "bytewrist/config.hpp"
#include "bytewrist/expected.hpp"

namespace bytewrist {

inline Expected<ActuationMap, ActuationError> actuation_of(const Config& config) {
  const auto& m = config.motors;
  return ActuationMap::create(config.actuation, {m[0].direction, m[1].direction, m[2].direction},
                              {m[0].zero_offset, m[1].zero_offset, m[2].zero_offset});
}

}  // namespace bytewrist
