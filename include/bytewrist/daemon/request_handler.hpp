// The socket side of the daemon: each request judged against the loop's newest snapshot and the
// daemon's state table, setpoints and trajectories handed to the loop through its channels, enable,
// disable and clear_fault forwarded to the loop's mailbox (and its answer awaited), status served
// from the snapshot. Runs on the socket thread only.
#pragma once

#include <array>
#include <atomic>

#include "bytewrist/control/gain_bounds.hpp"
#include "bytewrist/daemon/dump_writer.hpp"
#include "bytewrist/ipc/server.hpp"
#include "bytewrist/kinematics/workspace.hpp"
#include "bytewrist/loop/control_loop.hpp"

namespace bytewrist::daemon {

class LoopRequestHandler final : public ipc::RequestHandler {
 public:
  // How long enable, disable and clear_fault wait for the loop's answer.
  static constexpr int kAnswerTimeoutMs = 5000;
  // How long a trajectory waits for a free plan: the loop frees one in the cycle it takes one, so
  // only a loop that has not cycled for this long leaves none.
  static constexpr int kPlanWaitMs = 50;

  // `realtime`: whether the loop thread runs SCHED_FIFO (for the status object). `gain_bounds`:
  // each motor's run-time gains bounds (none allows no change).
  LoopRequestHandler(loop::LoopChannels& channels, const kinematics::Workspace& workspace,
                     const std::atomic<bool>& realtime, int answer_timeout_ms = kAnswerTimeoutMs,
                     int plan_wait_ms = kPlanWaitMs,
                     std::array<control::GainBounds, 3> gain_bounds = {})
      : channels_(channels),
        workspace_(workspace),
        realtime_(realtime),
        answer_timeout_ms_(answer_timeout_ms),
        plan_wait_ms_(plan_wait_ms),
        gain_bounds_(gain_bounds) {}

  ipc::Reply handle(const ipc::Request& request) override;
  nlohmann::json snapshot() override;
  // Status then names the newest flight-recorder dump this writer wrote.
  void show_dumps(const DumpWriter* dumps) noexcept { dumps_ = dumps; }

 private:
  ipc::Reply set(const ipc::Request& request, const loop::StatusRecord& now);
  ipc::Reply trajectory(const ipc::Request& request, const loop::StatusRecord& now);
  ipc::Reply gains(const ipc::Request& request, const loop::StatusRecord& now);
  ipc::Reply forward(control::Request request);
  control::Trajectory* free_plan();

  loop::LoopChannels& channels_;
  const kinematics::Workspace& workspace_;
  const std::atomic<bool>& realtime_;
  int answer_timeout_ms_;
  int plan_wait_ms_;
  const DumpWriter* dumps_ = nullptr;
  std::array<control::GainBounds, 3> gain_bounds_;
};

}  // namespace bytewrist::daemon
