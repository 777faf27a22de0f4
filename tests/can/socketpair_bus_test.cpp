// The FdCanBus code path, driven through the socketpair double.
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <array>
#include <thread>

#include "bytewrist/can/socketpair_bus.hpp"
#include "bytewrist/rt/clock.hpp"

namespace bytewrist::can {
namespace {

using std::chrono::milliseconds;

CanFrame frame(std::uint32_t id, std::uint8_t first_byte = 0, bool extended = true) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.data[0] = first_byte;
  return f;
}

SocketPair make_pair(int send_buffer = 0) {
  auto pair = SocketPair::create(send_buffer);
  EXPECT_TRUE(pair.has_value());
  return std::move(*pair);
}

MonotonicTime soon() {
  return MonotonicClock::now() + milliseconds(500);
}

TEST(SocketPairBus, DeliversASentFrameToThePeerUnchanged) {
  auto pair = make_pair();
  const CanFrame sent = frame(0x0300FD01, 0x5A);
  ASSERT_TRUE(pair.bus.send(sent).has_value());
  const auto seen = pair.peer.next_sent(soon());
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(*seen, sent);
  EXPECT_EQ(pair.bus.counters().tx, 1u);
}

TEST(SocketPairBus, ReceivesAnInjectedExtendedFrameWithAMonotonicTimestamp) {
  auto pair = make_pair();
  const MonotonicTime before = MonotonicClock::now();
  ASSERT_TRUE(pair.peer.inject(frame(0x028001FD, 0x7E)));
  const auto received = pair.bus.receive(soon());
  ASSERT_TRUE(received.has_value());
  EXPECT_EQ(received->frame, frame(0x028001FD, 0x7E));
  EXPECT_GE(received->received_at, before);
  EXPECT_LE(received->received_at, MonotonicClock::now());
  EXPECT_EQ(pair.bus.counters().rx, 1u);
}

TEST(SocketPairBus, KeepsAStandardFrameStandard) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.peer.inject(frame(0x07F, 0xFF, false)));
  const auto received = pair.bus.receive(soon());
  ASSERT_TRUE(received.has_value());
  EXPECT_FALSE(received->frame.extended);
  EXPECT_EQ(received->frame.id, 0x07Fu);
}

TEST(SocketPairBus, TimesOutAtADeadlineAlreadyPassedWithoutWaiting) {
  auto pair = make_pair();
  const auto received = pair.bus.receive(MonotonicClock::now() - milliseconds(1));
  ASSERT_FALSE(received.has_value());
  EXPECT_EQ(received.error(), ReceiveError::timed_out);
}

TEST(SocketPairBus, WaitsUntilTheDeadlineWhenNothingArrives) {
  auto pair = make_pair();
  const MonotonicTime deadline = MonotonicClock::now() + milliseconds(20);
  const auto received = pair.bus.receive(deadline);
  ASSERT_FALSE(received.has_value());
  EXPECT_EQ(received.error(), ReceiveError::timed_out);
  EXPECT_GE(MonotonicClock::now(), deadline);
}

TEST(SocketPairBus, ConsumesErrorFramesAndReturnsTheNextDataFrame) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.peer.inject_error(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE}));
  ASSERT_TRUE(pair.peer.inject(frame(0x028001FD)));
  const auto received = pair.bus.receive(soon());
  ASSERT_TRUE(received.has_value());
  EXPECT_EQ(received->frame.id, 0x028001FDu);
  EXPECT_EQ(pair.bus.counters().error_frames, 1u);
  EXPECT_EQ(pair.bus.counters().rx, 1u);
}

TEST(SocketPairBus, ReportsBusOffFromAnErrorFrame) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.peer.inject_error(CAN_ERR_BUSOFF, {}));
  EXPECT_FALSE(pair.bus.receive(MonotonicClock::now()).has_value());
  EXPECT_EQ(pair.bus.state(), BusState::bus_off);
}

TEST(SocketPairBus, ReportsAFullTransmitQueueAsQueueFullAndCountsTheDrop) {
  auto pair = make_pair(1);  // the smallest send buffer the kernel allows
  Status<SendError> result = Ok{};
  int sent = 0;
  while ((result = pair.bus.send(frame(0x017FFF01))).has_value() && sent < 100000) ++sent;
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error(), SendError::queue_full);
  EXPECT_EQ(pair.bus.counters().tx_dropped, 1u);
  EXPECT_EQ(pair.bus.counters().tx, static_cast<std::uint64_t>(sent));
}

TEST(SocketPairBus, ReportsTheInterfaceDownWhenThePeerVanishes) {
  auto pair = make_pair();
  pair.peer.disconnect();
  const auto received = pair.bus.receive(soon());
  ASSERT_FALSE(received.has_value());
  EXPECT_EQ(received.error(), ReceiveError::interface_down);
  EXPECT_EQ(pair.bus.state(), BusState::interface_down);
}

TEST(SocketPairBus, FailsASendToAVanishedPeerAsInterfaceDown) {
  auto pair = make_pair();
  pair.peer.disconnect();
  const auto sent = pair.bus.send(frame(0x0300FD01));
  ASSERT_FALSE(sent.has_value());
  EXPECT_EQ(sent.error(), SendError::interface_down);
  EXPECT_EQ(pair.bus.counters().io_errors, 1u);
}

TEST(SocketPairBus, ClampsALengthAboveEightOntoEight) {
  auto pair = make_pair();
  CanFrame long_frame = frame(0x0300FD01);
  long_frame.len = 12;
  ASSERT_TRUE(pair.bus.send(long_frame).has_value());
  const auto seen = pair.peer.next_sent(soon());
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->len, 8);
}

TEST(SocketPairBus, SendsABatchInOrderAndCountsEveryFrame) {
  auto pair = make_pair();
  const std::array<CanFrame, 3> batch{frame(0x017FFF01, 1), frame(0x017FFF02, 2),
                                      frame(0x017FFF03, 3)};
  const auto sent = pair.bus.send_batch(batch);
  ASSERT_TRUE(sent.has_value());
  EXPECT_EQ(*sent, 3u);
  for (const CanFrame& expected : batch) {
    const auto seen = pair.peer.next_sent(soon());
    ASSERT_TRUE(seen.has_value());
    EXPECT_EQ(*seen, expected);
  }
  EXPECT_EQ(pair.bus.counters().tx, 3u);
}

TEST(SocketPairBus, ReceivesEveryPendingFrameInOneBatchAndConsumesErrorFrames) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.peer.inject(frame(0x028001FD, 1)));
  ASSERT_TRUE(pair.peer.inject_error(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE}));
  ASSERT_TRUE(pair.peer.inject(frame(0x028002FD, 2)));
  ASSERT_TRUE(pair.peer.inject(frame(0x028003FD, 3)));
  std::array<CanFrame, 8> out{};
  const auto got = pair.bus.receive_batch(out);
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(*got, 3u);
  EXPECT_EQ(out[0].id, 0x028001FDu);
  EXPECT_EQ(out[1].data[0], 2);
  EXPECT_EQ(out[2].id, 0x028003FDu);
  EXPECT_EQ(pair.bus.state(), BusState::error_passive);
  EXPECT_EQ(pair.bus.counters().rx, 3u);
  EXPECT_EQ(pair.bus.counters().error_frames, 1u);
}

TEST(SocketPairBus, ABatchReceiveWithNothingPendingReturnsNoneWithoutWaiting) {
  auto pair = make_pair();
  std::array<CanFrame, 4> out{};
  const auto got = pair.bus.receive_batch(out);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, 0u);
}

TEST(SocketPairBus, ABatchReceiveTakesNoMoreThanItsBufferAndLeavesTheRestQueued) {
  auto pair = make_pair();
  for (std::uint8_t i = 0; i < 3; ++i) ASSERT_TRUE(pair.peer.inject(frame(0x028001FD, i)));
  std::array<CanFrame, 2> out{};
  const auto first = pair.bus.receive_batch(out);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, 2u);
  const auto second = pair.bus.receive_batch(out);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(*second, 1u);
  EXPECT_EQ(out[0].data[0], 2);
}

TEST(SocketPairBus, ABatchReceiveReportsTheInterfaceDownWhenThePeerVanishes) {
  auto pair = make_pair();
  pair.peer.disconnect();
  std::array<CanFrame, 4> out{};
  const auto got = pair.bus.receive_batch(out);
  ASSERT_FALSE(got.has_value());
  EXPECT_EQ(got.error(), ReceiveError::interface_down);
  EXPECT_EQ(pair.bus.state(), BusState::interface_down);
}

TEST(SocketPairBus, ABatchSendToAVanishedPeerFailsAsInterfaceDown) {
  auto pair = make_pair();
  pair.peer.disconnect();
  const std::array<CanFrame, 3> batch{frame(0x017FFF01), frame(0x017FFF02), frame(0x017FFF03)};
  const auto sent = pair.bus.send_batch(batch);
  ASSERT_FALSE(sent.has_value());
  EXPECT_EQ(sent.error(), SendError::interface_down);
  EXPECT_EQ(pair.bus.state(), BusState::interface_down);
}

TEST(SocketPairBus, ABatchIntoAFullTransmitQueueCountsEveryFrameNotSentAsDropped) {
  auto pair = make_pair(1);
  int sent = 0;
  while (pair.bus.send(frame(0x017FFF01)).has_value() && sent < 100000) ++sent;
  const std::uint64_t dropped_before = pair.bus.counters().tx_dropped;
  const std::array<CanFrame, 3> batch{frame(0x017FFF01), frame(0x017FFF02), frame(0x017FFF03)};
  const auto result = pair.bus.send_batch(batch);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error(), SendError::queue_full);
  EXPECT_EQ(pair.bus.counters().tx_dropped - dropped_before, 3u);
}

TEST(SocketPairBus, AStampedReceiveGivesEachFrameItsArrivalNotTheTimeOfTheRead) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.bus.stamp_receptions().has_value());
  const MonotonicTime before = rt::now();
  ASSERT_TRUE(pair.peer.inject(frame(0x028001FD, 1)));
  const MonotonicTime injected = rt::now();
  std::this_thread::sleep_for(milliseconds(30));
  const MonotonicTime read_from = rt::now();
  std::array<ReceivedFrame, 4> out{};
  const auto got = pair.bus.receive_stamped(out);
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(*got, 1u);
  EXPECT_EQ(out[0].frame.id, 0x028001FDu);
  // The kernel stamped it when it arrived, before the read: between the two clock reads around
  // the write, to the realtime-to-monotonic conversion's microseconds.
  EXPECT_LT(out[0].received_at, read_from);
  EXPECT_GT(out[0].received_at, before - milliseconds(1));
  EXPECT_LT(out[0].received_at, injected + milliseconds(1));
}

TEST(SocketPairBus, SendsABatchAfterAStampedReceive) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.bus.stamp_receptions().has_value());
  ASSERT_TRUE(pair.peer.inject(frame(0x028001FD, 1)));
  std::array<ReceivedFrame, 4> out{};
  ASSERT_TRUE(pair.bus.receive_stamped(out).has_value());
  const std::array<CanFrame, 2> batch{frame(0x017FFF01, 1), frame(0x017FFF02, 2)};
  const auto sent = pair.bus.send_batch(batch);
  ASSERT_TRUE(sent.has_value());
  EXPECT_EQ(*sent, 2u);
  EXPECT_EQ(pair.peer.next_sent(soon()), batch[0]);
}

TEST(SocketPairBus, AStampedReceiveWithoutKernelStampsGivesTheTimeOfTheRead) {
  auto pair = make_pair();
  ASSERT_TRUE(pair.peer.inject(frame(0x028001FD, 1)));
  const MonotonicTime before_read = rt::now();
  std::array<ReceivedFrame, 4> out{};
  const auto got = pair.bus.receive_stamped(out);
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(*got, 1u);
  EXPECT_GE(out[0].received_at, before_read);
}

}  // namespace
}  // namespace bytewrist::can
