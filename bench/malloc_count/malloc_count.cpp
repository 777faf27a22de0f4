// libbytewrist-malloc-count.so: an LD_PRELOAD shim that counts heap allocations (malloc, calloc,
// realloc, the aligned variants; operator new goes through malloc) per thread, to show that the
// running daemon's loop thread allocates nothing per cycle. With BYTEWRIST_MALLOC_COUNT=PATH set, a
// thread of its own rewrites PATH once a second with one "TID COUNT" line per thread that has
// allocated. A measuring aid for bench/perf, never linked into the daemon.
#include <pthread.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

struct Slot {
  std::atomic<long> tid{0};
  std::atomic<unsigned long> count{0};
};
constexpr int kSlots = 512;  // threads beyond this many share the last slot
Slot slots[kSlots];
thread_local Slot* mine __attribute__((tls_model("initial-exec"))) = nullptr;

void count_one() {
  if (mine == nullptr) {
    const long tid = syscall(SYS_gettid);
    Slot* chosen = &slots[kSlots - 1];
    for (auto& slot : slots) {
      long expected = 0;
      if (slot.tid.compare_exchange_strong(expected, tid)) {
        chosen = &slot;
        break;
      }
    }
    mine = chosen;
  }
  mine->count.fetch_add(1, std::memory_order_relaxed);
}

void* report(void* path_arg) {
  const std::string path = static_cast<const char*>(path_arg);
  const std::string temporary = path + ".tmp";
  for (;;) {
    sleep(1);
    if (std::FILE* f = std::fopen(temporary.c_str(), "w")) {
      for (const auto& slot : slots) {
        const long tid = slot.tid.load();
        if (tid != 0) std::fprintf(f, "%ld %lu\n", tid, slot.count.load());
      }
      std::fclose(f);
      std::rename(temporary.c_str(), path.c_str());
    }
  }
  return nullptr;
}

// The reporter blocks every signal (it is created with all of them blocked), so that the host
// program's signal handling (a signalfd, a sigwait thread) sees them as if it did not exist.
__attribute__((constructor)) void start_reporter() {
  const char* path = std::getenv("BYTEWRIST_MALLOC_COUNT");
  if (path == nullptr || *path == '\0') return;
  sigset_t all, previous;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &previous);
  pthread_t thread;
  if (pthread_create(&thread, nullptr, report, const_cast<char*>(path)) == 0)
    pthread_detach(thread);
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) {
  count_one();
  return __libc_malloc(size);
}

void* calloc(std::size_t count, std::size_t size) {
  count_one();
  return __libc_calloc(count, size);
}

void* realloc(void* pointer, std::size_t size) {
  count_one();
  return __libc_realloc(pointer, size);
}

void* memalign(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_one();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}

}  // extern "C"
