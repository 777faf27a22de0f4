// bus_limit_check: the system tests' independent check that no frame on the bus commanded a pose
// outside the workspace limit. It reads a `candump -L` capture (the bus, not the daemon's word) and
// decodes every operation-control frame to the configured motors with the codec. After every such
// frame (not only after a cycle's burst: a stall between two frames of one cycle leaves the motors
// at the mixed command for that long) it maps the newest commanded position of every motor (a
// motor without a new frame holds its last command) through the config's actuation map and
// forward kinematics. Prints how many commanded poses it checked; exit 1 at the first pose with
// pitch^2 + roll^2 >= RADIUS^2 (or one FK cannot solve), printing the frame that made it; exit 2
// on bad usage. With --poses FILE it also writes each checked pose there, one line each: the
// capture's line number (from 0) and roll, pitch, yaw, for an oracle that shares none of this code
// (tests/system/independent_fk.py). One process for the whole capture: a `bytewristctl fk` per pose
// is minutes inside user-mode Linux. It also reports the commanded pose's step per cycle: between
// two consecutive complete cycles (an operation frame to motors 1, 2 and 3 in turn, nothing else
// from the host between them), the norm of the change of roll, pitch and yaw, on a second line
// ("pose step per cycle: the largest X rad over N cycles"); with MAX_STEP, exit 1 at the first step
// beyond it.
//   bus_limit_check [--poses FILE] CONFIG CANDUMP_LOG RADIUS [MAX_STEP]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <variant>

#include "bytewrist/config/controller_settings.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/kinematics/kinematics.hpp"
#include "bytewrist/robstride/frame_text.hpp"
#include "bytewrist/robstride/models.hpp"
#include "bytewrist/robstride/protocol.hpp"

using namespace bytewrist;

int main(int argc, char** argv) {
  std::FILE* poses = nullptr;
  if (argc > 2 && std::string(argv[1]) == "--poses") {
    poses = std::fopen(argv[2], "w");
    if (!poses) {
      std::fprintf(stderr, "cannot write %s\n", argv[2]);
      return 2;
    }
    argc -= 2;
    argv += 2;
  }
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr,
                 "usage: bus_limit_check [--poses FILE] CONFIG CANDUMP_LOG RADIUS [MAX_STEP]\n");
    return 2;
  }
  auto config = config::load_config_file(argv[1]);
  if (!config) {
    std::fprintf(stderr, "%s: %s\n", config.error().key.c_str(), config.error().message.c_str());
    return 2;
  }
  const double radius = std::stod(argv[3]);
  const double max_step = argc == 5 ? std::stod(argv[4]) : INFINITY;
  auto kinematics = kinematics::Kinematics::create(config->geometry, config->geometry_tolerance);
  std::array<robstride::BusMotor, 3> motors{};
  for (int i = 0; i < 3; ++i) {
    motors[i].id = static_cast<robstride::MotorId>(config->motors[i].id);
    motors[i].ranges = *robstride::find_model(config->motors[i].model);
  }
  auto actuation = config::actuation_of(*config);
  if (!kinematics || !actuation) {
    std::fprintf(stderr, "the config's geometry or actuation does not build\n");
    return 2;
  }
  std::ifstream capture(argv[2]);
  if (!capture) {
    std::fprintf(stderr, "cannot read %s\n", argv[2]);
    return 2;
  }

  std::array<std::optional<double>, 3> commanded{};
  std::optional<kinematics::FkSolution> previous;
  long checked = 0;
  std::string last_line;
  long line_number = -1;
  // The pose the motors are commanded to once the frame `last_line` has gone out.
  const auto check_pose = [&]() -> bool {
    if (!commanded[0] || !commanded[1] || !commanded[2]) return true;
    const Eigen::Vector3d theta =
        actuation->theta_from_motor({*commanded[0], *commanded[1], *commanded[2]});
    auto fk = previous ? kinematics->forward(theta, *previous) : kinematics->forward(theta);
    const double tilt = fk ? std::hypot(fk->rpy[0], fk->rpy[1]) : NAN;
    if (!fk || !(tilt < radius)) {
      std::printf("outside the limit (tilt %.6f >= %.6f) after: %s\n", tilt, radius,
                  last_line.c_str());
      return false;
    }
    previous = *fk;
    ++checked;
    if (poses)
      std::fprintf(poses, "%ld %.12f %.12f %.12f\n", line_number, fk->rpy[0], fk->rpy[1],
                   fk->rpy[2]);
    return true;
  };
  // The cycles: `burst` counts the operation frames of this one in motor order; `cycle_pose`
  // is the pose of the last complete one, while nothing else has come from the host since.
  int burst = 0;
  std::optional<Eigen::Vector3d> cycle_pose;
  double largest_step = 0.0;
  long steps = 0;
  const auto end_of_cycle = [&]() -> bool {
    if (!previous) return true;  // the limit check has failed or not yet begun
    const Eigen::Vector3d pose = previous->rpy;
    if (cycle_pose) {
      Eigen::Vector3d change = pose - *cycle_pose;
      change[2] = std::remainder(change[2], 2.0 * M_PI);
      largest_step = std::max(largest_step, change.norm());
      ++steps;
      if (!(change.norm() <= max_step)) {
        std::printf("a pose step of %.6f rad in one cycle (more than %.6f) at: %s\n", change.norm(),
                    max_step, last_line.c_str());
        return false;
      }
    }
    cycle_pose = pose;
    return true;
  };
  for (std::string line; std::getline(capture, line);) {
    ++line_number;
    auto frame = robstride::parse_candump_line(line);
    if (!frame) continue;
    for (int i = 0; i < 3; ++i) {
      auto message = robstride::decode_request(*frame, motors[i].id, motors[i].ranges);
      if (!message) continue;
      const auto* control = std::get_if<robstride::OperationControl>(&*message);
      if (i == 0) {
        if (burst != 0 && burst != 3) cycle_pose.reset();  // the last cycle lacked a frame
        burst = control ? 1 : 0;
      } else {
        burst = control && burst == i ? i + 1 : 0;
      }
      if (burst == 0) cycle_pose.reset();
      if (!control) continue;
      commanded[i] = control->command.position;
      last_line = line;
      if (!check_pose()) return 1;
      if (burst == 3 && !end_of_cycle()) return 1;
    }
  }
  if (poses) std::fclose(poses);
  if (checked == 0) {
    std::printf("no operation-control frame to all three motors in %s\n", argv[2]);
    return 1;
  }
  std::printf("%ld\npose step per cycle: the largest %.6f rad over %ld cycles\n", checked,
              largest_step, steps);
  return 0;
}
