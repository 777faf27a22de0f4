// Shared fixtures of the kinematics tests: the Table 1 mechanism.
#pragma once

#include <gtest/gtest.h>

#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::kinematics::test {

inline const Kinematics& table1() {
  static const Kinematics kinematics = *Kinematics::create(Geometry{});
  return kinematics;
}

}  // namespace bytewrist::kinematics::test
