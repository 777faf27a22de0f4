// The design relations of eq. 1, checked with a tolerance.
#include "bytewrist/kinematics/geometry_validation.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace bytewrist::kinematics {
namespace {

std::string mismatch(double lhs, double rhs, double tolerance) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%.6g != %.6g (tolerance %g mm)", lhs, rhs, tolerance);
  return buffer;
}

Status<GeometryError> positive(const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return Ok{};
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%g is not a finite positive length", value);
  return unexpected(GeometryError{std::string(name) + " > 0", buffer});
}

}  // namespace

Status<GeometryError> validate_geometry(const Geometry& g, double tolerance) {
  if (!std::isfinite(tolerance) || tolerance < 0.0) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%g is not a finite non-negative tolerance", tolerance);
    return unexpected(GeometryError{"tolerance >= 0", buffer});
  }
  const struct {
    const char* name;
    double value;
  } lengths[] = {{"R1", g.R1}, {"R2", g.R2}, {"h", g.h}, {"Rl", g.Rl}, {"l1", g.l1}, {"l2", g.l2}};
  for (const auto& length : lengths) {
    if (auto ok = positive(length.name, length.value); !ok) return ok;
  }
  // h / cos(atan(R1 / h)) is the distance O1 -> P_i, i.e. hypot(R1, h).
  const double slant = g.h / std::cos(std::atan(g.R1 / g.h));
  if (!(std::abs(g.Rl + g.l2 - slant) <= tolerance)) {
    return unexpected(
        GeometryError{"Rl + l2 = h / cos(theta0)", mismatch(g.Rl + g.l2, slant, tolerance)});
  }
  if (!(std::abs(g.Rl + g.l1 - g.R2) <= tolerance)) {
    return unexpected(GeometryError{"Rl + l1 = R2", mismatch(g.Rl + g.l1, g.R2, tolerance)});
  }
  return Ok{};
}

}  // namespace bytewrist::kinematics
