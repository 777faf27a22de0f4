// The system kit's independent witness of a stall of the whole machine: a sleeper at the highest
// SCHED_FIFO priority that wakes every PERIOD_US on absolute CLOCK_MONOTONIC deadlines and appends
// to LOG each time it was not run for MIN_GAP_US or more ("START END", the two wake-ups around
// the gap, seconds of CLOCK_MONOTONIC). Nothing outranks it: a gap it saw is a gap of the whole
// machine (the host's), never one the daemon made. It prints "ready" once at its priority.
//   stall_witness LOG PERIOD_US MIN_GAP_US PRIORITY
#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

namespace {

constexpr long kNsPerSecond = 1'000'000'000L;

long long ns_of(const timespec& t) {
  return t.tv_sec * static_cast<long long>(kNsPerSecond) + t.tv_nsec;
}

timespec timespec_of(long long ns) {
  return timespec{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: stall_witness LOG PERIOD_US MIN_GAP_US PRIORITY\n");
    return 2;
  }
  const long long period_ns = std::atoll(argv[2]) * 1000LL;
  const long long min_gap_ns = std::atoll(argv[3]) * 1000LL;
  const int fd = open(argv[1], O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0 || period_ns <= 0 || min_gap_ns <= period_ns) {
    std::fprintf(stderr, "stall_witness: cannot open %s or bad period/gap: %s\n", argv[1],
                 std::strerror(errno));
    return 2;
  }
  sched_param param{};
  param.sched_priority = std::atoi(argv[4]);
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    // Below the loop it would see the daemon's own stalls as the machine's: no witness at all.
    std::fprintf(stderr, "stall_witness: cannot run at SCHED_FIFO %d: %s\n", param.sched_priority,
                 std::strerror(errno));
    return 1;
  }
  mlockall(MCL_CURRENT | MCL_FUTURE);  // best effort: a page fault is a gap of its own
  std::printf("ready\n");
  std::fflush(stdout);

  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  long long last = ns_of(now);
  long long next = last + period_ns;
  for (;;) {
    const timespec deadline = timespec_of(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    clock_gettime(CLOCK_MONOTONIC, &now);
    const long long woke = ns_of(now);
    if (woke - last >= min_gap_ns) {
      char line[64];
      const int n =
          std::snprintf(line, sizeof line, "%lld.%09lld %lld.%09lld\n", last / kNsPerSecond,
                        last % kNsPerSecond, woke / kNsPerSecond, woke % kNsPerSecond);
      if (write(fd, line, static_cast<size_t>(n)) != n) return 1;
    }
    last = woke;
    next += period_ns;
    if (next <= woke) next = woke + period_ns;  // after a gap: from now on, no burst of catch-up
  }
}
