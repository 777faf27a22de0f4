// The mechanism's dimensions (Table 1 of the paper), in millimetres.
#pragma once

namespace bytewrist::kinematics {

struct Geometry {
  double R1 = 27.35;  // radius of the driving-linkage joints P1..P3, plane z = 0, centre O0
  double R2 = 30.0;   // radius of the platform joints P4..P6, around O1
  double h = 27.35;   // O0 -> O1 along +z
  double Rl = 25.0;   // arc radius of the arc link
  double l1 = 5.0;    // straight segments of the arc link
  double l2 = 13.68;
};

}  // namespace bytewrist::kinematics
