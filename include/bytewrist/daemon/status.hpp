// The loop's snapshot as the socket shows it (docs/protocol.md, "The status object"). Runs on the
// socket thread, never in the loop.
#pragma once

#include <array>

#include "bytewrist/ipc/status.hpp"
#include "bytewrist/loop/snapshot.hpp"

namespace bytewrist::daemon {

ipc::StatusSnapshot to_status(const loop::LoopSnapshot& snapshot, bool realtime);

}  // namespace bytewrist::daemon
