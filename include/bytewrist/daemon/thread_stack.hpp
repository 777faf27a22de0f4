// Threads with a stack of a chosen size. A std::thread gets the process default (RLIMIT_STACK,
// 8 MB), and mlockall(MCL_CURRENT | MCL_FUTURE) faults in and locks every byte of it: bytewristd
// gives each of its threads a stack sized for that thread's deepest call instead.
#pragma once

#include <pthread.h>

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace bytewrist::daemon {

// A joinable thread (joined on destruction) whose stack is stack_bytes (at least
// PTHREAD_STACK_MIN), above a guard page, named `name` (rt::name_this_thread) before its body
// runs. Neither copyable nor movable: the thread refers to this object.
class SizedThread {
 public:
  // Throws std::system_error when the thread cannot be started (as std::thread does).
  SizedThread(std::size_t stack_bytes, std::string_view name, std::function<void()> body);
  ~SizedThread();
  SizedThread(const SizedThread&) = delete;
  SizedThread& operator=(const SizedThread&) = delete;

  void join();  // idempotent

 private:
  static void* trampoline(void* self) noexcept;

  std::string name_;
  std::function<void()> body_;
  pthread_t thread_{};
  bool joinable_ = false;
};

// Sets the stack size of the threads started from now on without an explicit one (std::thread,
// those started inside libraries and other modules). Throws std::system_error when refused.
void set_default_thread_stack(std::size_t stack_bytes);

// Writes every page of the calling thread's stack below the caller's frame, so that the thread's
// deeper calls never take a first-touch page fault (with memory locked, mlockall has already done
// this; without, this still avoids the faults). For threads started by pthread_create (not the
// process's main thread, whose stack is mapped as it grows).
void prefault_stack();

}  // namespace bytewrist::daemon
