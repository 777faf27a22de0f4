// Typed errors of the kinematics core. They carry numbers, not strings, so the real-time path can
// return them without allocating; message() builds the text only at the edges (CLI, logs).
#pragma once

#include <string>

namespace bytewrist::kinematics {

enum class KinematicsErrc {
  kNonFiniteInput,  // a NaN or an infinity in the input
  kUnreachable,     // IK: |sin phi_i| > 1 for some leg: the linkage cannot reach the pose
  kNotConverged,    // FK: Newton did not reach the tolerance within its iteration budget
  kOffHomeBranch,   // FK: converged, but to an assembly mode other than the home branch
  kSingular,        // a Jacobian/velocity map is (numerically) singular at this pose
};

struct KinematicsError {
  KinematicsErrc code = KinematicsErrc::kNonFiniteInput;
  int leg = -1;        // 0..2 when one leg is at fault, else -1
  double value = 0.0;  // the offending number: |sin phi|, residual, 1/cond, |B_ii|, ...

  // e.g. "unreachable pose: leg 1 needs |sin phi| = 1.12 > 1"
  std::string message() const;
};

}  // namespace bytewrist::kinematics
