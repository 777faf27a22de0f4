// move-wrist SOCKET ROLL PITCH YAW: enables the wrist behind SOCKET, asks for the pose (rad), waits
// up to 20 s for the measured pose to come within 0.03 rad of it, prints that pose and disables.
// The pose is asked for again at each look with a time-to-live: should this program freeze or
// die on the way, the wrist comes to rest instead of going on.
// Exit 0 when it got there, 1 when the daemon refused or it did not, 2 on bad arguments.
#include <array>
#include <bytewrist/ipc/client.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

int fail(const char* what, const bytewrist::ipc::ClientError& error) {
  std::fprintf(stderr, "move-wrist: %s: %s\n", what, error.message.c_str());
  return 1;
}

// Whether the measured pose (null elements while the motors' feedback gives none) is near goal.
bool near(const nlohmann::json& rpy, const std::array<double, 3>& goal) {
  if (!rpy.is_array() || rpy.size() != 3) return false;
  double sum = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!rpy[i].is_number()) return false;
    sum += std::pow(rpy[i].get<double>() - goal[i], 2);
  }
  return std::sqrt(sum) < 0.03;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: move-wrist SOCKET ROLL PITCH YAW\n");
    return 2;
  }
  const std::array<double, 3> goal{std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
  auto client = bytewrist::ipc::Client::connect(argv[1]);
  if (!client) return fail("connect", client.error());
  if (auto enabled = client->enable(); !enabled) return fail("enable", enabled.error());
  constexpr auto kLook = std::chrono::milliseconds(50);
  constexpr double kTtl_s = 0.25;  // a few looks: one late look does not stop the wrist

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto set = client->set(goal, kTtl_s); !set) return fail("set", set.error());
    auto status = client->status();
    if (!status) return fail("status", status.error());
    const nlohmann::json& measured = (*status)["rpy_meas"];
    if (near(measured, goal)) {
      std::printf("reached %s\n", measured.dump().c_str());
      auto disabled = client->disable();
      return disabled ? 0 : fail("disable", disabled.error());
    }
    std::this_thread::sleep_for(kLook);
  }
  std::fprintf(stderr, "move-wrist: the wrist did not reach the pose in 20 s\n");
  return 1;
}
