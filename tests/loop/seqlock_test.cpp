#include "bytewrist/loop/seqlock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "bytewrist/loop/setpoint_slot.hpp"

namespace bytewrist::loop {
namespace {

struct Triple {
  std::uint64_t a = 0, b = 0, c = 0;  // a writer always stores three equal numbers
};

TEST(Seqlock, ReadsBackTheValueLastStored) {
  Seqlock<Triple> lock;
  lock.store(Triple{7, 8, 9});
  Triple out;
  ASSERT_TRUE(lock.try_load(out));
  EXPECT_EQ(out.a, 7u);
  EXPECT_EQ(out.b, 8u);
  EXPECT_EQ(out.c, 9u);
}

TEST(Seqlock, VersionGrowsWithEveryStore) {
  Seqlock<Triple> lock;
  const auto before = lock.version();
  lock.store(Triple{1, 1, 1});
  EXPECT_EQ(lock.version(), before + 2);
}

TEST(Seqlock, NeverHandsAReaderATornValueUnderConcurrentWrites) {
  Seqlock<Triple> lock;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> reads{0};
  std::uint64_t last = 0;
  // The writer goes on until the reader has read often enough: on a loaded machine it could
  // otherwise finish before the reader ran at all, and nothing would have been read concurrently.
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= 200'000 || reads.load() < 1000; ++i) {
      lock.store(Triple{i, i, i});
      last = i;
    }
    done = true;
  });
  std::uint64_t newest = 0;
  while (!done) {
    Triple out;
    if (!lock.try_load(out)) continue;
    reads.fetch_add(1);
    ASSERT_EQ(out.a, out.b);
    ASSERT_EQ(out.b, out.c);
    ASSERT_GE(out.a, newest);  // values never go back in time
    newest = out.a;
  }
  writer.join();
  EXPECT_GE(reads.load(), 1000u);
  EXPECT_EQ(lock.load().a, last);
}

TEST(SetpointSlot, HandsTheLoopTheNewestSetpointWithItsStamp) {
  SetpointSlot slot;
  slot.write({0.1, 0.2, 0.3}, from_ns(100));
  slot.write({0.4, 0.5, 0.6}, from_ns(200));
  const Setpoint sp = slot.read_or(Setpoint{});
  EXPECT_EQ(sp.rpy[0], 0.4);
  EXPECT_EQ(sp.stamp, from_ns(200));
  EXPECT_EQ(sp.sequence, 2u);
}

TEST(SetpointSlot, ReportsNoSetpointBeforeTheFirstWrite) {
  SetpointSlot slot;
  EXPECT_EQ(slot.read_or(Setpoint{}).sequence, 0u);
}

TEST(SetpointSlot, KeepsEveryWriteWholeWithSeveralWritersAndAReader) {
  SetpointSlot slot;
  std::atomic<bool> done{false};
  auto writer = [&](double value) {
    for (int i = 0; i < 20'000; ++i) slot.write({value, value, value}, from_ns(i));
  };
  std::thread w1(writer, 1.0), w2(writer, 2.0);
  std::thread reader([&] {
    Setpoint previous{};
    while (!done) {
      const Setpoint sp = slot.read_or(previous);
      ASSERT_EQ(sp.rpy[0], sp.rpy[1]);
      ASSERT_EQ(sp.rpy[1], sp.rpy[2]);
      ASSERT_GE(sp.sequence, previous.sequence);
      previous = sp;
    }
  });
  w1.join();
  w2.join();
  done = true;
  reader.join();
  EXPECT_EQ(slot.read_or(Setpoint{}).sequence, 40'000u);
}

}  // namespace
}  // namespace bytewrist::loop
