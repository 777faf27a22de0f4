// A thread's name as the kernel keeps it: at most 15 characters.
#include "bytewrist/rt/thread_name.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace bytewrist::rt {
namespace {

std::string named_on_a_thread(std::string_view name) {
  std::string seen;
  std::thread([&] {
    name_this_thread(name);
    seen = this_threads_name();
  }).join();
  return seen;
}

TEST(ThreadName, NamesTheCallingThread) {
  EXPECT_EQ(named_on_a_thread("bw-loop"), "bw-loop");
}

TEST(ThreadName, CutsALongerNameToTheKernelsFifteenCharacters) {
  EXPECT_EQ(named_on_a_thread("bw-a-name-far-too-long"), "bw-a-name-far-t");
}

}  // namespace
}  // namespace bytewrist::rt
