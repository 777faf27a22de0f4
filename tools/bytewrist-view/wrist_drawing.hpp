// The wrist as the page draws it: the measured motor positions through the configured actuation
// map and the kinematics module's FK (the daemon's own model), then the joints of the three legs
// and the platform (kinematics/linkage.hpp), as JSON for three.js. The page only draws what it is
// given; it computes no kinematics of its own.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/kinematics.hpp"

namespace bytewrist::view {

class WristDrawing {
 public:
  // The geometry and the actuation map of a validated config; a message when they do not make a
  // mechanism.
  static Expected<WristDrawing, std::string> create(const config::Config& config);

  // {"rpy", "R" (rows), "centre", "legs": [{"base", "arc": [points from a_i to v_i], "platform"}],
  // "platform_home": the platform joints at home relative to O1}; mm and rad. A message when the
  // positions are not finite or FK finds no pose.
  Expected<nlohmann::json, std::string> from_motors(const std::array<double, 3>& motor) const;
  Expected<nlohmann::json, std::string> from_theta(const std::array<double, 3>& theta) const;

  // What the page needs once: the geometry's lengths.
  nlohmann::json geometry() const;

 private:
  WristDrawing(kinematics::Kinematics kinematics, kinematics::ActuationMap actuation)
      : kinematics_(std::move(kinematics)), actuation_(std::move(actuation)) {}

  kinematics::Kinematics kinematics_;
  kinematics::ActuationMap actuation_;
};

}  // namespace bytewrist::view
