// A trajectory longer than one request carries (kMaxPointsPerRequest), sent as overlapping chunks.
// The daemon lets a new trajectory take over from its own first point's time on, the old one going
// on until then; so chunk k+1 starts at a point chunk k also holds, and is sent after chunk k has
// begun and ahead of its own start. All chunks keep the whole trajectory's t0 and the points' own
// times: the point where one chunk takes over is the same number in both, and the join is exact.
// Chunk k also goes on `overlap` - 1 points past that join, so its interpolation up to the join
// sees the same neighbours as the whole trajectory's, and a chunk sent late still finds the old
// one on the same path.
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/timed_pose.hpp"
#include "bytewrist/ipc/client.hpp"

namespace bytewrist::ipc {

struct ChunkingOptions {
  std::size_t max_points = kMaxPointsPerRequest;  // per chunk: 2 .. kMaxPointsPerRequest
  std::size_t overlap = 10;  // points consecutive chunks share: 1 .. max_points - 1
  double lead_s = 0.5;       // a chunk is sent this long before it takes over (>= 0)
};

enum class ChunkingError { no_points, bad_chunk_size, bad_overlap, bad_lead };
std::string_view to_string(ChunkingError error);

struct TrajectoryChunk {
  std::vector<TimedPose> points;  // times relative to the trajectory's t0, as in the whole list
  double send_at = 0.0;           // CLOCK_MONOTONIC s: when to send this chunk
};

struct ChunkedTrajectory {
  double t0 = 0.0;  // CLOCK_MONOTONIC s, the same for every chunk
  std::vector<TrajectoryChunk> chunks;

  // CLOCK_MONOTONIC s of the last point: the daemon holds it from then on.
  double t_end() const { return t0 + chunks.back().points.back().t; }
};

// Splits `points` (times relative to `t0`, as a trajectory request takes them) into chunks of at
// most options.max_points. Chunk 0 is due `lead_s` before the first point's time; chunk k > 0 the
// same before its own first point's, but never before the midpoint of chunk k-1's first point and
// its own, so that chunk k-1 has taken over when chunk k arrives. The points themselves are not
// checked here: Client::trajectory refuses bad ones before sending.
Expected<ChunkedTrajectory, ChunkingError> split_into_chunks(const std::vector<TimedPose>& points,
                                                             double t0,
                                                             const ChunkingOptions& options = {});

// Sends each chunk at its send_at (absolute deadlines on CLOCK_MONOTONIC: a late wake-up does not
// delay the later chunks; a chunk already due is sent at once) and returns the daemon's replies, in
// order. Stops at the first error (a refusal, a lost daemon): the chunks sent so far stay in force.
// While waiting it asks `keep_going` (if given) at least every 50 ms; once that says false it sends
// nothing more and returns the replies so far (fewer than the chunks).
Expected<std::vector<nlohmann::json>, ClientError> send_chunked(
    Client& client, const ChunkedTrajectory& trajectory,
    const std::function<bool()>& keep_going = {});

}  // namespace bytewrist::ipc
