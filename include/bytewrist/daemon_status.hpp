// The loop's snapshot as the socket shows it (spec/interfaces.md status object). Runs on the socket
// thread, never in the loop.
#pragma once

#include <array>

#include "bytewrist/ipc_status.hpp"
#include "bytewrist/loop_snapshot.hpp"

namespace bytewrist {

ipc::StatusSnapshot to_status(const LoopSnapshot& snapshot, bool realtime);

}  // namespace bytewrist
