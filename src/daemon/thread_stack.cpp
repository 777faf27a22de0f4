#include "bytewrist/daemon/thread_stack.hpp"

#include <limits.h>
#include <unistd.h>

#include <cstdint>
#include <system_error>
#include <utility>

#include "bytewrist/rt/thread_name.hpp"

namespace bytewrist::daemon {

namespace {

void check(int error, const char* what) {
  if (error != 0) throw std::system_error(error, std::generic_category(), what);
}

// pthread_attr_setstacksize refuses less than PTHREAD_STACK_MIN.
std::size_t at_least_minimum(std::size_t bytes) {
  const auto minimum = static_cast<std::size_t>(PTHREAD_STACK_MIN);
  return bytes < minimum ? minimum : bytes;
}

}  // namespace

SizedThread::SizedThread(std::size_t stack_bytes, std::string_view name, std::function<void()> body)
    : name_(name), body_(std::move(body)) {
  pthread_attr_t attr;
  check(pthread_attr_init(&attr), "pthread_attr_init");
  int error = pthread_attr_setstacksize(&attr, at_least_minimum(stack_bytes));
  if (error == 0) error = pthread_create(&thread_, &attr, &SizedThread::trampoline, this);
  pthread_attr_destroy(&attr);
  check(error, "pthread_create");
  joinable_ = true;
}

SizedThread::~SizedThread() {
  join();
}

void SizedThread::join() {
  if (!joinable_) return;
  pthread_join(thread_, nullptr);
  joinable_ = false;
}

// noexcept: an exception escaping the body ends the process, as with std::thread.
void* SizedThread::trampoline(void* self) noexcept {
  auto* thread = static_cast<SizedThread*>(self);
  rt::name_this_thread(thread->name_);
  thread->body_();
  return nullptr;
}

void set_default_thread_stack(std::size_t stack_bytes) {
  pthread_attr_t attr;
  check(pthread_attr_init(&attr), "pthread_attr_init");
  int error = pthread_attr_setstacksize(&attr, at_least_minimum(stack_bytes));
  if (error == 0) error = pthread_setattr_default_np(&attr);
  pthread_attr_destroy(&attr);
  check(error, "pthread_setattr_default_np");
}

void prefault_stack() {
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return;
  void* lowest = nullptr;  // the lowest usable byte, just above the guard page
  std::size_t size = 0;
  const int error = pthread_attr_getstack(&attr, &lowest, &size);
  pthread_attr_destroy(&attr);
  if (error != 0) return;
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  volatile char here = 0;
  // A page short of this frame: what is above it is in use, or already resident.
  const std::uintptr_t end = reinterpret_cast<std::uintptr_t>(&here) - page;
  for (auto at = reinterpret_cast<std::uintptr_t>(lowest); at < end; at += page) {
    volatile char* byte = reinterpret_cast<volatile char*>(at);
    *byte = *byte;  // a write: a read alone would map the shared zero page
  }
}

}  // namespace bytewrist::daemon
