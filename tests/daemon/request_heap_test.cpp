// A trajectory request, however it is crafted, is parsed within the heap the daemon keeps resident
// for requests (kRequestHeap): the live heap bytes of this binary are counted around
// parse_request() only, and their peak is held to it.
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "bytewrist/ipc/request.hpp"
#include "thread_stacks.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> live{0};
std::atomic<long> peak{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// AddressSanitizer replaces operator new and delete itself (see tests/loop/no_allocation_test.cpp).
constexpr bool kCountingBuild = false;
#else
constexpr bool kCountingBuild = true;

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  if (counting.load(std::memory_order_relaxed)) {
    const long now = live += static_cast<long>(malloc_usable_size(p));
    if (now > peak) peak = now;
  }
  return p;
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  if (p != nullptr && counting.load(std::memory_order_relaxed)) {
    live -= static_cast<long>(malloc_usable_size(p));
  }
  std::free(p);
}
void operator delete[](void* p) noexcept {
  operator delete(p);
}
void operator delete(void* p, std::size_t) noexcept {
  operator delete(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  operator delete(p);
}
#endif

namespace bytewrist::daemon {
namespace {

std::size_t peak_heap_parsing(const std::string& line) {
  live = 0;
  peak = 0;
  counting = true;
  { [[maybe_unused]] const auto request = ipc::parse_request(line); }
  counting = false;
  return static_cast<std::size_t>(peak.load());
}

std::string trajectory_of(const std::string& point, std::size_t max_bytes) {
  std::string line = R"({"cmd":"trajectory","points":[)" + point;
  while (line.size() + point.size() + 3 < max_bytes) line += "," + point;
  return line + "]}";
}

TEST(RequestHeap, TheLargestRealTrajectoryFitsTheRequestHeap) {
  if (!kCountingBuild) GTEST_SKIP() << "counted in the normal build";
  std::string line = R"({"cmd":"trajectory","points":[)";
  for (std::size_t i = 0; i < kMaxTrajectoryPoints; ++i) {
    line += (i ? "," : "") + std::string(R"({"t":)") + std::to_string(0.001 * (i + 1.0)) +
            R"(,"rpy":[0.123456789012345,-0.123456789012345,3.14159265358979]})";
  }
  line += "]}";
  ASSERT_TRUE(ipc::parse_request(line));
  EXPECT_LE(peak_heap_parsing(line), kRequestHeap);
}

TEST(RequestHeap, ATrajectoryOfTinyValuesStaysWithinTheRequestHeap) {
  if (!kCountingBuild) GTEST_SKIP() << "counted in the normal build";
  for (const char* tiny : {"{}", "[]", "0", R"({"":0})"}) {
    const std::string line = trajectory_of(tiny, ipc::kMaxTrajectoryLine);
    EXPECT_LE(peak_heap_parsing(line), kRequestHeap) << "points of " << tiny;
    EXPECT_FALSE(ipc::parse_request(line)) << "points of " << tiny;
  }
}

}  // namespace
}  // namespace bytewrist::daemon
