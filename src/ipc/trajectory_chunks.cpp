#include "bytewrist/ipc/trajectory_chunks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "bytewrist/rt/clock.hpp"

namespace bytewrist::ipc {

std::string_view to_string(ChunkingError error) {
  switch (error) {
    case ChunkingError::no_points:
      return "a trajectory needs at least one point";
    case ChunkingError::bad_chunk_size:
      return "chunks hold 2 to 2000 points";
    case ChunkingError::bad_overlap:
      return "chunks share 1 to (points per chunk - 1) points";
    case ChunkingError::bad_lead:
      return "the lead must be a finite time >= 0";
  }
  return "unknown chunking error";
}

Expected<ChunkedTrajectory, ChunkingError> split_into_chunks(const std::vector<TimedPose>& points,
                                                             double t0,
                                                             const ChunkingOptions& options) {
  if (points.empty()) return unexpected(ChunkingError::no_points);
  if (options.max_points < 2 || options.max_points > kMaxPointsPerRequest) {
    return unexpected(ChunkingError::bad_chunk_size);
  }
  if (options.overlap < 1 || options.overlap >= options.max_points) {
    return unexpected(ChunkingError::bad_overlap);
  }
  if (!std::isfinite(options.lead_s) || options.lead_s < 0) {
    return unexpected(ChunkingError::bad_lead);
  }

  ChunkedTrajectory trajectory;
  trajectory.t0 = t0;
  const std::size_t step = options.max_points - options.overlap;
  for (std::size_t first = 0;; first += step) {
    const std::size_t end = std::min(points.size(), first + options.max_points);
    TrajectoryChunk chunk;
    chunk.points.assign(points.begin() + static_cast<std::ptrdiff_t>(first),
                        points.begin() + static_cast<std::ptrdiff_t>(end));
    const double takes_over = t0 + points[first].t;
    chunk.send_at = takes_over - options.lead_s;
    if (!trajectory.chunks.empty()) {
      const double previous_takes_over = t0 + trajectory.chunks.back().points.front().t;
      chunk.send_at = std::max(chunk.send_at, 0.5 * (previous_takes_over + takes_over));
    }
    trajectory.chunks.push_back(std::move(chunk));
    if (end == points.size()) break;
  }
  return trajectory;
}

Expected<std::vector<nlohmann::json>, ClientError> send_chunked(
    Client& client, const ChunkedTrajectory& trajectory, const std::function<bool()>& keep_going) {
  constexpr double kAskEvery_s = 0.05;
  std::vector<nlohmann::json> replies;
  replies.reserve(trajectory.chunks.size());
  for (const TrajectoryChunk& chunk : trajectory.chunks) {
    for (;;) {
      if (keep_going && !keep_going()) return replies;
      const double now = monotonic_seconds();
      if (now >= chunk.send_at) break;
      const double wake = keep_going ? std::min(chunk.send_at, now + kAskEvery_s) : chunk.send_at;
      rt::sleep_until(from_ns(static_cast<std::int64_t>(std::llround(wake * 1e9))));
    }
    auto reply = client.trajectory(chunk.points, trajectory.t0);
    if (!reply) return unexpected(reply.error());
    replies.push_back(std::move(*reply));
  }
  return replies;
}

}  // namespace bytewrist::ipc
