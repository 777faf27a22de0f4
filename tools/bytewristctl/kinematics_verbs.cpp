// bytewristctl: the offline kinematics verbs ik, fk and jacobian (README, "Command line"). They
// load the geometry and actuation mapping from the config, solve with the kinematics core and print
// either one JSON object per line (--json) or a readable table. Every failure is a VerbError:
// nothing is printed on stdout unless the whole result is valid.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/kinematics/actuation.hpp"
#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/kinematics/workspace.hpp"
#include "default_paths.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

using Json = nlohmann::ordered_json;

// What the verbs need from a config, each part validated by the core that uses it.
struct Model {
  kinematics::Kinematics kinematics;
  kinematics::ActuationMap actuation;
  kinematics::Workspace workspace;
};

Model load_model(const std::string& path) {
  const auto config = config::load_config_file(path);
  if (!config) throw VerbError(kExitConfig, path + ": " + config.error().what());
  auto kinematics = kinematics::Kinematics::create(config->geometry, config->geometry_tolerance);
  if (!kinematics)
    throw VerbError(kExitConfig, path + ": geometry: " + kinematics.error().message());
  auto actuation = config::actuation_of(*config);
  if (!actuation) throw VerbError(kExitConfig, path + ": " + actuation.error().message());
  auto workspace =
      kinematics::Workspace::create(config->workspace.radius, config->workspace.margin);
  if (!workspace) throw VerbError(kExitConfig, path + ": " + workspace.error().message());
  return Model{*kinematics, *actuation, *workspace};
}

Json array(const Eigen::Vector3d& v) {
  return Json::array({v[0], v[1], v[2]});
}

Json rows(const Eigen::Matrix3d& m) {
  return Json::array(
      {array(m.row(0).transpose()), array(m.row(1).transpose()), array(m.row(2).transpose())});
}

std::string text(const Eigen::Vector3d& v) {
  char buffer[96];
  // + 0.0 prints a negative zero as 0.
  std::snprintf(buffer, sizeof buffer, "[%.10f, %.10f, %.10f]", v[0] + 0.0, v[1] + 0.0, v[2] + 0.0);
  return buffer;
}

void print_line(const std::string& name, const std::string& value) {
  std::printf("%-15s %s\n", name.c_str(), value.c_str());
}

void print_matrix(const std::string& name, const Eigen::Matrix3d& m) {
  for (int r = 0; r < 3; ++r) print_line(r == 0 ? name : "", text(m.row(r).transpose()));
}

Eigen::Vector3d vector_of(const std::vector<double>& values) {
  return {values.at(0), values.at(1), values.at(2)};
}

[[noreturn]] void fail(const kinematics::KinematicsError& error) {
  throw VerbError(kExitError, error.message());
}

int run_ik(const CommonOptions& common, const Eigen::Vector3d& rpy) {
  const Model model = load_model(config_path(common));
  const auto ik = model.kinematics.inverse(rpy);
  if (!ik) fail(ik.error());
  const Eigen::Vector3d motor = model.actuation.motor_from_theta(ik->theta);
  const bool in_workspace = model.workspace.contains(rpy);
  if (common.json) {
    const Json out{{"rpy", array(rpy)},
                   {"theta", array(ik->theta)},
                   {"phi", array(ik->phi)},
                   {"motor", array(motor)},
                   {"in_workspace", in_workspace}};
    std::printf("%s\n", out.dump().c_str());
  } else {
    print_line("rpy", text(rpy));
    print_line("theta", text(ik->theta));
    print_line("phi", text(ik->phi));
    print_line("motor", text(motor));
    print_line("in_workspace", in_workspace ? "yes" : "no (outside the tilt limit)");
  }
  return 0;
}

int run_fk(const CommonOptions& common, const Eigen::Vector3d& theta) {
  const Model model = load_model(config_path(common));
  const auto fk = model.kinematics.forward(theta);
  if (!fk) fail(fk.error());
  if (common.json) {
    const Json out{{"theta", array(theta)},
                   {"rpy", array(fk->rpy)},
                   {"phi", array(fk->phi)},
                   {"conditioning", fk->conditioning},
                   {"in_workspace", model.workspace.contains(fk->rpy)}};
    std::printf("%s\n", out.dump().c_str());
  } else {
    print_line("theta", text(theta));
    print_line("rpy", text(fk->rpy));
    print_line("phi", text(fk->phi));
    char conditioning[32];
    std::snprintf(conditioning, sizeof conditioning, "%.4f", fk->conditioning);
    print_line("conditioning", conditioning);
    print_line("in_workspace", model.workspace.contains(fk->rpy) ? "yes" : "no");
  }
  return 0;
}

int run_jacobian(const CommonOptions& common, const Eigen::Vector3d& theta) {
  const Model model = load_model(config_path(common));
  const auto fk = model.kinematics.forward(theta);
  if (!fk) fail(fk.error());
  const auto rpy_rate = model.kinematics.rpy_rate_jacobian(theta, fk->R);
  if (!rpy_rate) fail(rpy_rate.error());
  const auto omega = model.kinematics.omega_jacobian(theta, fk->R);
  if (!omega) fail(omega.error());
  if (common.json) {
    const Json out{{"rpy_rate", rows(*rpy_rate)},
                   {"omega", rows(*omega)},
                   {"rpy", array(fk->rpy)},
                   {"conditioning", fk->conditioning}};
    std::printf("%s\n", out.dump().c_str());
  } else {
    print_line("rpy", text(fk->rpy));
    print_matrix("d(rpy)/dtheta", *rpy_rate);
    print_matrix("d(omega)/dtheta", *omega);
  }
  return 0;
}

// One verb taking three numbers. The numbers are one positional vector of exactly three, so that
// CLI11 hands "-0.2" to it as a value instead of reading it as an option.
void add_three_number_verb(CLI::App& app, CommonOptions& common, const VerbSink& run,
                           const std::string& name, const std::string& description,
                           const std::string& names,
                           int (*body)(const CommonOptions&, const Eigen::Vector3d&)) {
  CLI::App* verb = app.add_subcommand(name, description);
  auto values = std::make_shared<std::vector<double>>();
  verb->add_option("values", *values, names)->expected(3)->required();
  verb->add_flag("--json", common.json, "one JSON object per line");
  verb->add_option("--config", common.config_path, "config file (geometry, actuation)");
  verb->callback([&common, run, values, body] {
    run([&common, values, body] { return body(common, vector_of(*values)); });
  });
}

}  // namespace

void add_kinematics_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  add_three_number_verb(app, common, run, "ik", "inverse kinematics: pose (rad) -> theta, motors",
                        "ROLL PITCH YAW (rad)", run_ik);
  add_three_number_verb(app, common, run, "fk", "forward kinematics: theta (rad) -> pose",
                        "T1 T2 T3 (rad)", run_fk);
  add_three_number_verb(app, common, run, "jacobian",
                        "Jacobians d(rpy)/d(theta) and d(omega)/d(theta) at theta",
                        "T1 T2 T3 (rad)", run_jacobian);
}

}  // namespace bytewrist::ctl
