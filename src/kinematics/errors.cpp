// Text of the kinematics core's typed errors, built only on demand (never on the real-time path).
#include <cstdio>
#include <string>

#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/errors.hpp"
#include "bytewrist/kinematics/workspace.hpp"

namespace bytewrist::kinematics {
namespace {

std::string format(const char* fmt, int leg, double value) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, fmt, leg, value);
  return buffer;
}

}  // namespace

std::string KinematicsError::message() const {
  switch (code) {
    case KinematicsErrc::kNonFiniteInput:
      return "non-finite input (NaN or infinity)";
    case KinematicsErrc::kUnreachable:
      return format("unreachable pose: leg %d needs |sin phi| = %.6g > 1", leg + 1, value);
    case KinematicsErrc::kNotConverged:
      return format("forward kinematics did not converge (leg %d residual %.3g)", leg + 1, value);
    case KinematicsErrc::kOffHomeBranch:
      return format("forward kinematics converged off the home branch (leg %d cos phi = %.6g)",
                    leg + 1, value);
    case KinematicsErrc::kSingular:
      return format("singular configuration (leg %d, measure %.3g)", leg + 1, value);
  }
  return "unknown kinematics error";
}

std::string WorkspaceError::message() const {
  switch (code) {
    case WorkspaceErrc::kBadLimits:
      return "workspace limits must satisfy radius > 0 and 0 <= margin < radius, all finite";
    case WorkspaceErrc::kNonFiniteInput:
      return "non-finite pose (NaN or infinity)";
  }
  return "unknown workspace error";
}

std::string ActuationError::message() const {
  switch (code) {
    case ActuationErrc::kNonFinite:
      return motor >= 0 ? "actuation: non-finite zero offset of motor " + std::to_string(motor + 1)
                        : std::string("actuation: non-finite matrix entry or home angle");
    case ActuationErrc::kNotInvertible:
      return "actuation: the matrix is not invertible";
    case ActuationErrc::kBadDirection:
      return "actuation: direction of motor " + std::to_string(motor + 1) + " must be +1 or -1";
  }
  return "unknown actuation error";
}

}  // namespace bytewrist::kinematics
