// Splitting a long trajectory into overlapping requests, and sending them in order.
#include "bytewrist/ipc/trajectory_chunks.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "ipc/test_socket.hpp"

namespace bytewrist::ipc {
namespace {

// n points 10 ms apart from t = first_t, each pose distinct.
std::vector<TimedPose> evenly_spaced(std::size_t n, double first_t = 0.0) {
  std::vector<TimedPose> points;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = first_t + static_cast<double>(i) * 0.01;
    points.push_back({t, {0.001 * static_cast<double>(i), -0.5 * t, 0.25}});
  }
  return points;
}

bool same(const TimedPose& a, const TimedPose& b) {
  return a.t == b.t && a.rpy == b.rpy;
}

TEST(SplitIntoChunks, KeepsATrajectoryThatFitsInOneRequestWhole) {
  const auto points = evenly_spaced(kMaxPointsPerRequest);
  const auto split = split_into_chunks(points, 50.0);
  ASSERT_TRUE(split);
  ASSERT_EQ(split->chunks.size(), 1u);
  EXPECT_EQ(split->chunks[0].points.size(), points.size());
  EXPECT_EQ(split->t0, 50.0);
  EXPECT_EQ(split->t_end(), 50.0 + points.back().t);
}

TEST(SplitIntoChunks, NeverPutsMoreThanTheMaximumInAChunkAndCoversEveryPointInOrder) {
  const auto points = evenly_spaced(7001);
  const auto split = split_into_chunks(points, 0.0);
  ASSERT_TRUE(split);
  ASSERT_EQ(split->chunks.size(), 4u);  // 1990 new points per chunk after the first's 2000
  std::vector<TimedPose> joined;
  for (const auto& chunk : split->chunks) {
    EXPECT_LE(chunk.points.size(), kMaxPointsPerRequest);
    EXPECT_GE(chunk.points.size(), 2u);
    // A chunk drops what it shares with the previous one from the point where it takes over.
    while (!joined.empty() && joined.back().t >= chunk.points.front().t) joined.pop_back();
    joined.insert(joined.end(), chunk.points.begin(), chunk.points.end());
  }
  ASSERT_EQ(joined.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) ASSERT_TRUE(same(joined[i], points[i])) << i;
  EXPECT_TRUE(same(split->chunks.back().points.back(), points.back()));
}

TEST(SplitIntoChunks, ConsecutiveChunksShareTheOverlapPointsExactly) {
  const auto points = evenly_spaced(25);
  const auto split = split_into_chunks(points, 7.0, {.max_points = 10, .overlap = 3, .lead_s = 0});
  ASSERT_TRUE(split);
  // Starts 0, 7, 14, 21 (seven new points per chunk), the last one short.
  ASSERT_EQ(split->chunks.size(), 4u);
  EXPECT_EQ(split->chunks[3].points.size(), 4u);
  for (std::size_t k = 0; k + 1 < split->chunks.size(); ++k) {
    const auto& current = split->chunks[k].points;
    const auto& next = split->chunks[k + 1].points;
    ASSERT_EQ(current.size(), 10u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_TRUE(same(current[current.size() - 3 + i], next[i]))
          << "chunk " << k << " point " << i;
    }
    EXPECT_TRUE(same(next.front(), points[7 * (k + 1)]));
  }
}

TEST(SplitIntoChunks, KeepsTheWholeTrajectorysT0AndThePointsOwnTimesInEveryChunk) {
  const auto points = evenly_spaced(30, 0.25);
  const auto split = split_into_chunks(points, 1000.0, {.max_points = 8, .overlap = 2});
  ASSERT_TRUE(split);
  EXPECT_EQ(split->t0, 1000.0);
  std::size_t index = 0;
  for (const auto& chunk : split->chunks) {
    // Each chunk's first point is one of the whole list's, not moved to t = 0.
    while (!same(points[index], chunk.points.front())) ++index;
    for (const auto& point : chunk.points) EXPECT_TRUE(same(point, points[index++]));
    index -= 2;
  }
  EXPECT_EQ(split->t_end(), 1000.0 + points.back().t);
}

TEST(SplitIntoChunks, SendsEachChunkTheLeadBeforeItTakesOver) {
  // 1 s per 100-point chunk: the 0.3 s lead fits after the previous chunk's start.
  const auto points = evenly_spaced(400);
  const auto split =
      split_into_chunks(points, 20.0, {.max_points = 101, .overlap = 1, .lead_s = 0.3});
  ASSERT_TRUE(split);
  ASSERT_EQ(split->chunks.size(), 4u);
  for (const auto& chunk : split->chunks) {
    EXPECT_DOUBLE_EQ(chunk.send_at, 20.0 + chunk.points.front().t - 0.3);
  }
}

TEST(SplitIntoChunks, SendsAShortChunkOnlyAfterThePreviousOneHasTakenOver) {
  // 0.1 s per chunk, a 0.5 s lead: each chunk goes out halfway between the two starts.
  const auto points = evenly_spaced(31);
  const auto split =
      split_into_chunks(points, 20.0, {.max_points = 11, .overlap = 1, .lead_s = 0.5});
  ASSERT_TRUE(split);
  ASSERT_EQ(split->chunks.size(), 3u);
  EXPECT_DOUBLE_EQ(split->chunks[0].send_at, 19.5);
  for (std::size_t k = 1; k < split->chunks.size(); ++k) {
    const double previous_start = 20.0 + split->chunks[k - 1].points.front().t;
    const double start = 20.0 + split->chunks[k].points.front().t;
    EXPECT_DOUBLE_EQ(split->chunks[k].send_at, 0.5 * (previous_start + start));
    EXPECT_GT(split->chunks[k].send_at, previous_start);
    EXPECT_LT(split->chunks[k].send_at, start);
  }
}

TEST(SplitIntoChunks, RefusesOptionsThatCannotMakeProgressOrExceedARequest) {
  const auto points = evenly_spaced(10);
  EXPECT_EQ(split_into_chunks({}, 0.0).error(), ChunkingError::no_points);
  EXPECT_EQ(split_into_chunks(points, 0.0, {.max_points = 1, .overlap = 0}).error(),
            ChunkingError::bad_chunk_size);
  EXPECT_EQ(split_into_chunks(points, 0.0, {.max_points = kMaxPointsPerRequest + 1}).error(),
            ChunkingError::bad_chunk_size);
  EXPECT_EQ(split_into_chunks(points, 0.0, {.max_points = 5, .overlap = 5}).error(),
            ChunkingError::bad_overlap);
  EXPECT_EQ(split_into_chunks(points, 0.0, {.max_points = 5, .overlap = 0}).error(),
            ChunkingError::bad_overlap);
  EXPECT_EQ(split_into_chunks(points, 0.0, {.lead_s = -1.0}).error(), ChunkingError::bad_lead);
}

TEST(SendChunked, SendsEveryChunkInOrderWithTheCommonT0AndReturnsTheReplies) {
  const std::string dir = testing_support::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/bytewrist.sock";
  {
    std::size_t answered = 0;
    testing_support::LineServer server(path, [&answered](const std::string& line) {
      const auto request = nlohmann::json::parse(line);
      return nlohmann::json{{"ok", true}, {"points", request["points"].size()}, {"n", answered++}};
    });
    ASSERT_TRUE(server.listening());
    auto client = Client::connect(path);
    ASSERT_TRUE(client) << client.error().message;
    // Due already: t0 in the past, so nothing waits.
    const auto split = split_into_chunks(evenly_spaced(25), monotonic_seconds() - 100.0,
                                         {.max_points = 10, .overlap = 3});
    ASSERT_TRUE(split);
    const auto replies = send_chunked(*client, *split);
    ASSERT_TRUE(replies) << replies.error().message;
    ASSERT_EQ(replies->size(), split->chunks.size());
    const auto lines = server.lines();
    ASSERT_EQ(lines.size(), split->chunks.size());
    for (std::size_t k = 0; k < lines.size(); ++k) {
      EXPECT_EQ((*replies)[k]["n"], k);
      const auto request = nlohmann::json::parse(lines[k]);
      EXPECT_EQ(request["cmd"], "trajectory");
      EXPECT_EQ(request["t0"].get<double>(), split->t0);
      ASSERT_EQ(request["points"].size(), split->chunks[k].points.size());
      EXPECT_EQ(request["points"][0]["t"].get<double>(), split->chunks[k].points.front().t);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(SendChunked, StopsAtTheFirstRefusal) {
  const std::string dir = testing_support::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/bytewrist.sock";
  {
    std::size_t answered = 0;
    testing_support::LineServer server(path, [&answered](const std::string&) {
      if (answered++ == 1) return nlohmann::json{{"ok", false}, {"error", "not enabled"}};
      return nlohmann::json{{"ok", true}};
    });
    ASSERT_TRUE(server.listening());
    auto client = Client::connect(path);
    ASSERT_TRUE(client) << client.error().message;
    const auto split = split_into_chunks(evenly_spaced(40), monotonic_seconds() - 100.0,
                                         {.max_points = 10, .overlap = 2});
    ASSERT_TRUE(split);
    ASSERT_EQ(split->chunks.size(), 5u);
    const auto replies = send_chunked(*client, *split);
    ASSERT_FALSE(replies);
    EXPECT_EQ(replies.error().kind, ClientError::Kind::refused);
    EXPECT_EQ(replies.error().message, "not enabled");
    EXPECT_EQ(server.lines().size(), 2u);
  }
  std::filesystem::remove_all(dir);
}

TEST(SendChunked, SendsNothingMoreOnceKeepGoingSaysStop) {
  const std::string dir = testing_support::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/bytewrist.sock";
  {
    testing_support::LineServer server(path, [](const std::string&) {
      return nlohmann::json{{"ok", true}};
    });
    ASSERT_TRUE(server.listening());
    auto client = Client::connect(path);
    ASSERT_TRUE(client) << client.error().message;
    const auto split = split_into_chunks(evenly_spaced(40), monotonic_seconds() - 100.0,
                                         {.max_points = 10, .overlap = 2});
    ASSERT_TRUE(split);
    const auto replies =
        send_chunked(*client, *split, [&server] { return server.lines().empty(); });
    ASSERT_TRUE(replies) << replies.error().message;
    EXPECT_EQ(replies->size(), 1u);
    EXPECT_EQ(server.lines().size(), 1u);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bytewrist::ipc
