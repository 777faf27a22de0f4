// A client of the daemon's socket (docs/protocol.md): one connection, one request at a time, each
// answered by one reply. A reply with "ok": false becomes a `refused` error carrying the daemon's
// message; a daemon that cannot be reached, hangs up or does not answer in time is `unreachable`.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/timed_pose.hpp"

namespace bytewrist::ipc {

struct ClientError {
  enum class Kind {
    unreachable,  // no daemon at the path, connection lost, or no reply in time
    refused,      // the daemon answered "ok": false; message = its "error"
    protocol,     // the daemon sent something that is not a JSON object line with "ok"
  };
  Kind kind;
  std::string message;
};

// The most points a client puts in one trajectory request (the daemon takes up to
// kMaxTrajectoryPoints); longer trajectories go as chunks (trajectory_chunks.hpp).
inline constexpr std::size_t kMaxPointsPerRequest = 2000;

// CLOCK_MONOTONIC now in seconds: the clock of status "t" and of a trajectory's t0.
double monotonic_seconds();

// The ttl for a stream of sets at `rate_hz`: three of its periods, so that one late set does not
// stop the wrist, and at least 200 ms, longer than a loaded host's stalls of the sender (20-200 ms
// on a computer that is not real-time; at most 10 s).
double stream_ttl(double rate_hz);

class Client {
 public:
  static constexpr std::chrono::milliseconds kDefaultTimeout{2000};

  static Expected<Client, ClientError> connect(const std::string& path,
                                               std::chrono::milliseconds timeout = kDefaultTimeout);

  Client(Client&& other) noexcept;
  Client& operator=(Client&& other) noexcept;
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  ~Client();

  // Sends one request object and returns its reply (with "ok": true).
  Expected<nlohmann::json, ClientError> request(const nlohmann::json& request);

  Expected<nlohmann::json, ClientError> status();
  // The reply says whether the daemon clamped the target ("clamped", "rpy"). `ttl` (s, in
  // (0, 10]): with no newer set within it the wrist comes to rest (a stream's dead-man: a few
  // of its periods); none: the setpoint holds until the next.
  Expected<nlohmann::json, ClientError> set(const std::array<double, 3>& rpy,
                                            std::optional<double> ttl = std::nullopt);
  // Sends points (t in s relative to t0, strictly increasing, the first >= 0; 1 to
  // kMaxPointsPerRequest of them) as one trajectory request; t0 in monotonic_seconds(), omitted:
  // when the daemon accepts it. The reply has "points", "t0", "t_end" and "clamped". Points the
  // daemon would refuse, or that JSON cannot carry (non-finite), are refused here, nothing sent.
  Expected<nlohmann::json, ClientError> trajectory(const std::vector<TimedPose>& points,
                                                   std::optional<double> t0 = std::nullopt);
  Expected<nlohmann::json, ClientError> enable();
  // disable brings the motion to rest, damps, then stops; stop stops the drives at once.
  Expected<nlohmann::json, ClientError> disable();
  Expected<nlohmann::json, ClientError> stop();
  Expected<nlohmann::json, ClientError> clear_fault();

  // Turns this connection into a status stream at `hz`; read it with next() until done.
  Status<ClientError> subscribe(double hz);
  // The next status object of the subscription (waits up to the timeout).
  Expected<nlohmann::json, ClientError> next();

  const std::string& path() const { return path_; }

 private:
  Client(int fd, std::string path, std::chrono::milliseconds timeout);
  Status<ClientError> send_line(const std::string& line);
  Expected<nlohmann::json, ClientError> read_object();

  int fd_ = -1;
  std::string path_;
  std::chrono::milliseconds timeout_;
  std::string buffer_;  // bytes received past the last complete line
};

}  // namespace bytewrist::ipc
