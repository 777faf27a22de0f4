// Sized threads get the stack they ask for and their name, run their body once and are joined;
// the default stack applies to threads started without one; a pre-faulted stack is resident page
// by page.
#include "bytewrist/daemon/thread_stack.hpp"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "bytewrist/rt/thread_name.hpp"

namespace bytewrist::daemon {
namespace {

// glibc gives a new thread the cached stack of a finished one when that is at most 4x the size
// asked for: the stack sizes in this file are more than 4x apart, so each thread gets its own, and
// kDefault is above the 8 MiB of the std::threads that other tests of this binary ran before.
constexpr std::size_t kSmall = 16 * 1024;
constexpr std::size_t kMeasured = 192 * 1024;
constexpr std::size_t kPrefaulted = 1024 * 1024;
constexpr std::size_t kDefault = 12 * 1024 * 1024;

struct Stack {
  std::uintptr_t lowest = 0;
  std::size_t size = 0;
};

Stack this_threads_stack() {
  pthread_attr_t attr;
  EXPECT_EQ(pthread_getattr_np(pthread_self(), &attr), 0);
  void* lowest = nullptr;
  Stack stack;
  EXPECT_EQ(pthread_attr_getstack(&attr, &lowest, &stack.size), 0);
  pthread_attr_destroy(&attr);
  stack.lowest = reinterpret_cast<std::uintptr_t>(lowest);
  return stack;
}

std::size_t page_size() {
  return static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

// Pages of [lowest, lowest + bytes) that are resident, from mincore.
std::size_t resident_pages(std::uintptr_t lowest, std::size_t bytes) {
  std::vector<unsigned char> resident(bytes / page_size());
  EXPECT_EQ(mincore(reinterpret_cast<void*>(lowest), bytes, resident.data()), 0);
  std::size_t count = 0;
  for (unsigned char page : resident) count += page & 1;
  return count;
}

TEST(SizedThread, HasTheStackSizeItAskedFor) {
  std::size_t size = 0;
  SizedThread thread(kMeasured, "measured", [&] { size = this_threads_stack().size; });
  thread.join();
  // At least what it asked for, and not the 8 MiB default (a sanitizer's pthread_create may hand
  // out a cached larger stack: ThreadSanitizer gave 900 KiB for 192 KiB).
  EXPECT_GE(size, kMeasured);
  EXPECT_LT(size, std::size_t{8} << 20);
}

TEST(SizedThread, RunsItsBodyOnceOnAnotherThreadAndIsJoinedOnDestruction) {
  int runs = 0;
  std::thread::id ran_on;
  {
    SizedThread thread(kSmall, "once", [&] {
      ++runs;
      ran_on = std::this_thread::get_id();
    });
  }
  EXPECT_EQ(runs, 1);
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

TEST(SizedThread, IsNamedBeforeItsBodyRuns) {
  std::string name;
  SizedThread thread(kSmall, "bw-test-thread", [&] { name = rt::this_threads_name(); });
  thread.join();
  EXPECT_EQ(name, "bw-test-thread");
}

TEST(SizedThread, JoinTwiceIsHarmless) {
  SizedThread thread(kSmall, "twice", [] {});
  thread.join();
  thread.join();
}

TEST(DefaultThreadStack, AppliesToThreadsStartedWithoutAStackSize) {
  pthread_attr_t before;
  ASSERT_EQ(pthread_getattr_default_np(&before), 0);
  set_default_thread_stack(kDefault);
  std::size_t size = 0;
  std::thread([&] { size = this_threads_stack().size; }).join();
  ASSERT_EQ(pthread_setattr_default_np(&before), 0);  // the other tests' threads as they were
  pthread_attr_destroy(&before);
  EXPECT_EQ(size, kDefault);
}

TEST(PrefaultStack, MakesTheWholeStackBelowTheCallerResident) {
  std::size_t before = 0, after = 0, pages = 0;
  SizedThread thread(kPrefaulted, "prefaulted", [&] {
    const Stack stack = this_threads_stack();
    // The lower half of the stack is far below this frame and was never touched.
    pages = stack.size / 2 / page_size();
    before = resident_pages(stack.lowest, stack.size / 2);
    prefault_stack();
    after = resident_pages(stack.lowest, stack.size / 2);
  });
  thread.join();
  EXPECT_LT(before, pages);
  EXPECT_EQ(after, pages);
}

}  // namespace
}  // namespace bytewrist::daemon
