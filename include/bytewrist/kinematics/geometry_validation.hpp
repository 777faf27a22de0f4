// Checks a Geometry against the design relations of eq. 1 of the paper:
//   theta0 = atan(R1 / h),  Rl + l2 = h / cos(theta0),  Rl + l1 = R2.
// A config that violates them describes a different mechanism than the one the kinematics model.
#pragma once

#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/kinematics/geometry.hpp"

namespace bytewrist::kinematics {

struct GeometryError {
  std::string relation;  // the relation that failed, e.g. "Rl + l2 = h / cos(theta0)", "R1 > 0"
  std::string detail;    // the numbers, e.g. "38.68 != 38.6787 (tolerance 0.05 mm)"

  // "Rl + l2 = h / cos(theta0): 38.68 != 38.6787 (tolerance 0.05 mm)"
  std::string message() const { return relation + ": " + detail; }
};

inline constexpr double kDefaultGeometryTolerance = 0.05;  // mm

// Every length finite and > 0, tolerance finite and >= 0, and both relations of eq. 1 hold to
// within tolerance (mm).
Status<GeometryError> validate_geometry(const Geometry& geometry,
                                        double tolerance = kDefaultGeometryTolerance);

}  // namespace bytewrist::kinematics
