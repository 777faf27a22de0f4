#include "wrist_drawing.hpp"

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/kinematics/linkage.hpp"

namespace bytewrist::view {
namespace {

using json = nlohmann::json;

// Points along each 90° arc: enough for a smooth curve at the page's size.
constexpr int kArcPoints = 12;

json point(const Eigen::Vector3d& p) {
  return json::array({p.x(), p.y(), p.z()});
}

}  // namespace

Expected<WristDrawing, std::string> WristDrawing::create(const config::Config& config) {
  auto kinematics = kinematics::Kinematics::create(config.geometry, config.geometry_tolerance);
  if (!kinematics) return unexpected("geometry: " + kinematics.error().message());
  auto actuation = control::actuation_of(config::controller_settings(config));
  if (!actuation) return unexpected("actuation: " + actuation.error().message());
  return WristDrawing(std::move(*kinematics), std::move(*actuation));
}

Expected<json, std::string> WristDrawing::from_motors(const std::array<double, 3>& motor) const {
  const Eigen::Vector3d theta = actuation_.theta_from_motor({motor[0], motor[1], motor[2]});
  return from_theta({theta[0], theta[1], theta[2]});
}

Expected<json, std::string> WristDrawing::from_theta(const std::array<double, 3>& theta) const {
  const Eigen::Vector3d t{theta[0], theta[1], theta[2]};
  if (!t.allFinite()) return unexpected(std::string("no measured position to draw"));
  const auto fk = kinematics_.forward(t);
  if (!fk) return unexpected("forward kinematics: " + fk.error().message());
  const kinematics::LinkagePose pose = kinematics::linkage_pose(kinematics_, t, fk->R);
  const double Rl = kinematics_.geometry().Rl;
  json legs = json::array();
  json home = json::array();
  const kinematics::LinkagePose at_home =
      kinematics::linkage_pose(kinematics_, kinematics::home_theta(), Eigen::Matrix3d::Identity());
  for (int i = 0; i < 3; ++i) {
    const kinematics::LegPose& leg = pose.legs[static_cast<std::size_t>(i)];
    json arc = json::array();
    for (int k = 0; k < kArcPoints; ++k) {
      const double s = std::numbers::pi / 2.0 * k / (kArcPoints - 1);
      arc.push_back(point(pose.centre +
                          Rl * (std::cos(s) * leg.middle_axis + std::sin(s) * leg.platform_axis)));
    }
    legs.push_back({{"base", point(leg.base_joint)},
                    {"arc", std::move(arc)},
                    {"platform", point(leg.platform_joint)}});
    home.push_back(point(at_home.legs[static_cast<std::size_t>(i)].platform_joint - pose.centre));
  }
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({fk->R(r, 0), fk->R(r, 1), fk->R(r, 2)}));
  return json{{"rpy", point(fk->rpy)},
              {"R", std::move(rows)},
              {"centre", point(pose.centre)},
              {"legs", std::move(legs)},
              {"platform_home", std::move(home)}};
}

json WristDrawing::geometry() const {
  const kinematics::Geometry& g = kinematics_.geometry();
  return {{"R1", g.R1}, {"R2", g.R2}, {"h", g.h}, {"Rl", g.Rl}, {"l1", g.l1}, {"l2", g.l2}};
}

}  // namespace bytewrist::view
