// Real-time setup of the calling thread: SCHED_FIFO priority, memory locking, CPU affinity. Each
// step is optional; when the system does not permit it the step is skipped with a clear warning and
// the loop runs with normal scheduling (still correct, only with more jitter).
#pragma once

#include <string>
#include <vector>

namespace bytewrist::rt {

struct RtRequest {
  int priority = 0;  // SCHED_FIFO priority 1..99; 0 = leave the scheduling alone
  int cpu = -1;      // pin to this CPU; -1 = no pinning
  bool lock_memory = false;
};

struct RtOutcome {
  bool fifo = false;
  bool memory_locked = false;
  bool pinned = false;
  std::vector<std::string> warnings;  // one sentence per step that fell back
};

// Applies the request to the calling thread (and mlockall to the process).
RtOutcome apply_rt_setup(const RtRequest& request);

}  // namespace bytewrist::rt
