#include "bytewrist/ipc/client.hpp"

#include "bytewrist/ipc/request.hpp"
#include "bytewrist/rt/clock.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>

namespace bytewrist::ipc {
namespace {

using json = nlohmann::json;

// A reply longer than this is not one the daemon sends; stop instead of buffering without bound.
constexpr std::size_t kMaxReplyLine = 1u << 20;

Unexpected<ClientError> unreachable(std::string message) {
  return unexpected(ClientError{ClientError::Kind::unreachable, std::move(message)});
}
Unexpected<ClientError> protocol(std::string message) {
  return unexpected(ClientError{ClientError::Kind::protocol, std::move(message)});
}

Unexpected<ClientError> refused_here(std::string message) {
  return unexpected(ClientError{ClientError::Kind::refused, std::move(message)});
}

// Why the daemon would refuse these points (or JSON could not carry them); nullopt if it would not.
std::optional<std::string> trajectory_points_error(const std::vector<TimedPose>& points,
                                                   std::optional<double> t0) {
  if (t0 && !std::isfinite(*t0)) return "trajectory: t0 must be finite";
  if (points.empty()) return "trajectory: no points";
  if (points.size() > kMaxPointsPerRequest) {
    return "trajectory: " + std::to_string(points.size()) + " points, at most " +
           std::to_string(kMaxPointsPerRequest) + " in one request";
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TimedPose& point = points[i];
    const std::string where = "trajectory: point " + std::to_string(i) + ": ";
    if (!std::isfinite(point.t)) return where + "t must be finite";
    for (double value : point.rpy) {
      if (!std::isfinite(value)) return where + "rpy must be finite";
    }
    if (i == 0 && point.t < 0) return where + "t must be >= 0";
    if (i > 0 && !(point.t > points[i - 1].t))
      return where + "t must be after the previous point's";
  }
  return std::nullopt;
}

Expected<json, ClientError> checked(json reply) {
  const auto ok = reply.find("ok");
  if (ok == reply.end() || !ok->is_boolean()) return protocol("reply has no boolean \"ok\"");
  if (!ok->get<bool>()) {
    const auto error = reply.find("error");
    return unexpected(
        ClientError{ClientError::Kind::refused, error != reply.end() && error->is_string()
                                                    ? error->get<std::string>()
                                                    : std::string("refused without a reason")});
  }
  return reply;
}

}  // namespace

double monotonic_seconds() {
  return static_cast<double>(to_ns(rt::now())) * 1e-9;
}

double stream_ttl(double rate_hz) {
  constexpr double kPeriods = 3.0, kAtLeast_s = 0.2;
  return std::clamp(kPeriods / rate_hz, kAtLeast_s, kMaxSetpointTtl);
}

Expected<Client, ClientError> Client::connect(const std::string& path,
                                              std::chrono::milliseconds timeout) {
  sockaddr_un address{};
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    return unreachable("bad socket path \"" + path + "\"");
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0)
    return unreachable(std::string("cannot create a Unix socket: ") + std::strerror(errno));
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const int error = errno;
    ::close(fd);
    return unreachable("cannot reach the daemon at " + path + ": " + std::strerror(error));
  }
  // Sends to a daemon that stopped reading must not hang the client forever either.
  timeval send_timeout{};
  send_timeout.tv_sec = timeout.count() / 1000;
  send_timeout.tv_usec = (timeout.count() % 1000) * 1000;
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &send_timeout, sizeof send_timeout);
  return Client(fd, path, timeout);
}

Client::Client(int fd, std::string path, std::chrono::milliseconds timeout)
    : fd_(fd), path_(std::move(path)), timeout_(timeout) {}

Client::Client(Client&& other) noexcept
    : fd_(other.fd_),
      path_(std::move(other.path_)),
      timeout_(other.timeout_),
      buffer_(std::move(other.buffer_)) {
  other.fd_ = -1;
}

Client& Client::operator=(Client&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    timeout_ = other.timeout_;
    buffer_ = std::move(other.buffer_);
    other.fd_ = -1;
  }
  return *this;
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

Status<ClientError> Client::send_line(const std::string& line) {
  std::size_t sent_total = 0;
  while (sent_total < line.size()) {
    const ssize_t sent =
        ::send(fd_, line.data() + sent_total, line.size() - sent_total, MSG_NOSIGNAL);
    if (sent < 0) {
      if (errno == EINTR) continue;
      return unreachable("lost the connection to " + path_ + ": " + std::strerror(errno));
    }
    sent_total += static_cast<std::size_t>(sent);
  }
  return Ok{};
}

Expected<json, ClientError> Client::read_object() {
  const MonotonicTime deadline = rt::now() + timeout_;
  std::size_t newline;
  while ((newline = buffer_.find('\n')) == std::string::npos) {
    if (buffer_.size() > kMaxReplyLine) return protocol("reply line longer than 1 MiB");
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - rt::now()).count();
    if (left <= 0) return unreachable("no reply from " + path_ + " in time");
    pollfd waiting{fd_, POLLIN, 0};
    const int ready = ::poll(&waiting, 1, static_cast<int>(left));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return unreachable("no reply from " + path_ + " in time");
    char chunk[8192];
    const ssize_t got = ::recv(fd_, chunk, sizeof chunk, 0);
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (got < 0)
      return unreachable("lost the connection to " + path_ + ": " + std::strerror(errno));
    if (got == 0) return unreachable(path_ + " closed the connection");
    buffer_.append(chunk, static_cast<std::size_t>(got));
  }
  const std::string line = buffer_.substr(0, newline);
  buffer_.erase(0, newline + 1);
  json object = json::parse(line, nullptr, false);
  if (object.is_discarded() || !object.is_object()) {
    return protocol("reply is not a JSON object: " + line.substr(0, 200));
  }
  return object;
}

Expected<json, ClientError> Client::request(const json& request) {
  std::string line;
  try {
    line = request.dump() + "\n";
  } catch (const json::exception& e) {
    return protocol(std::string("request cannot be sent as JSON: ") + e.what());
  }
  if (auto sent = send_line(line); !sent) return unexpected(sent.error());
  auto reply = read_object();
  if (!reply) return reply;
  return checked(std::move(*reply));
}

Expected<json, ClientError> Client::status() {
  return request({{"cmd", "status"}});
}

Expected<json, ClientError> Client::set(const std::array<double, 3>& rpy,
                                        std::optional<double> ttl) {
  for (double value : rpy) {
    // JSON cannot carry NaN or inf; refuse here with the same words the daemon would use.
    if (!std::isfinite(value)) {
      return unexpected(ClientError{ClientError::Kind::refused, "setpoint must be finite"});
    }
  }
  json set{{"cmd", "set"}, {"rpy", {rpy[0], rpy[1], rpy[2]}}};
  if (ttl) {
    if (!(std::isfinite(*ttl) && *ttl > 0.0 && *ttl <= kMaxSetpointTtl)) {
      return refused_here("set: ttl must be a number of seconds, more than 0 and at most " +
                          std::to_string(static_cast<int>(kMaxSetpointTtl)));
    }
    set["ttl"] = *ttl;
  }
  return request(set);
}

Expected<json, ClientError> Client::trajectory(const std::vector<TimedPose>& points,
                                               std::optional<double> t0) {
  if (auto error = trajectory_points_error(points, t0)) return refused_here(std::move(*error));
  json encoded = json::array();
  encoded.get_ref<json::array_t&>().reserve(points.size());
  for (const TimedPose& point : points) {
    encoded.push_back({{"t", point.t}, {"rpy", {point.rpy[0], point.rpy[1], point.rpy[2]}}});
  }
  json request{{"cmd", "trajectory"}, {"points", std::move(encoded)}};
  if (t0) request["t0"] = *t0;
  return this->request(request);
}

Expected<json, ClientError> Client::enable() {
  return request({{"cmd", "enable"}});
}
Expected<json, ClientError> Client::disable() {
  return request({{"cmd", "disable"}});
}
Expected<json, ClientError> Client::stop() {
  return request({{"cmd", "stop"}});
}
Expected<json, ClientError> Client::clear_fault() {
  return request({{"cmd", "clear_fault"}});
}

Status<ClientError> Client::subscribe(double hz) {
  auto reply = request({{"cmd", "subscribe"}, {"hz", hz}});
  if (!reply) return unexpected(reply.error());
  return Ok{};
}

Expected<json, ClientError> Client::next() {
  auto object = read_object();
  if (!object) return object;
  return checked(std::move(*object));
}

}  // namespace bytewrist::ipc
