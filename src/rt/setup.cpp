#include "bytewrist/rt/setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace bytewrist::rt {

namespace {

std::string describe(const char* step, int error, const char* fallback) {
  return std::string(step) + " failed (" + std::strerror(error) + "); " + fallback;
}

}  // namespace

RtOutcome apply_rt_setup(const RtRequest& request) {
  RtOutcome out;
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      out.memory_locked = true;
    } else {
      out.warnings.push_back(describe("mlockall", errno,
                                      "memory stays pageable; raise RLIMIT_MEMLOCK or grant "
                                      "CAP_IPC_LOCK for fewer page-fault stalls"));
    }
  }
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int error = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (error == 0) {
      out.pinned = true;
    } else {
      out.warnings.push_back(describe("CPU affinity", error, "the loop may run on any CPU"));
    }
  }
  if (request.priority > 0) {
    sched_param param{};
    param.sched_priority = request.priority;
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (error == 0) {
      out.fifo = true;
    } else {
      out.warnings.push_back(describe("SCHED_FIFO", error,
                                      "running with normal scheduling; grant CAP_SYS_NICE or an "
                                      "rtprio limit for deterministic timing"));
    }
  }
  return out;
}

}  // namespace bytewrist::rt
