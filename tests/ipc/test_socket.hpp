// Helpers for the IPC tests: a temp directory for socket files, a fake daemon handler, and a raw
// line-oriented client that can misbehave on purpose.
#pragma once

#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <poll.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bytewrist/base/time.hpp"
#include "bytewrist/ipc/server.hpp"

namespace bytewrist::ipc::testing_support {

inline std::string make_temp_dir() {
  std::string pattern = "/tmp/bytewrist-ipc-test-XXXXXX";
  const char* made = ::mkdtemp(pattern.data());
  return made ? std::string(made) : std::string();
}

// Answers set with the target clamped onto |rpy| <= 0.68 per axis, refuses enable.
class FakeDaemon : public RequestHandler {
 public:
  Reply handle(const Request& request) override {
    std::lock_guard<std::mutex> lock(mutex_);
    handled.push_back(request);
    if (request.command == Command::enable) return Reply::refused("enable refused: fault latched");
    Reply reply;
    if (request.command == Command::set) {
      std::array<double, 3> applied = request.rpy;
      bool clamped = false;
      for (double& value : applied) {
        if (value > 0.68 || value < -0.68) {
          value = value > 0 ? 0.68 : -0.68;
          clamped = true;
        }
      }
      reply.clamped = clamped;
      reply.rpy = applied;
    }
    reply.state = "ready";
    return reply;
  }
  nlohmann::json snapshot() override {
    const double t = to_seconds(MonotonicClock::now());
    return {{"t", t},
            {"state", "ready"},
            {"motors", nlohmann::json::array()},
            {"loop", {{"cycles", ++snapshots}}}};
  }
  std::vector<Request> requests() {
    std::lock_guard<std::mutex> lock(mutex_);
    return handled;
  }
  std::atomic<std::uint64_t> snapshots{0};

 private:
  std::mutex mutex_;
  std::vector<Request> handled;
};

// A raw client: connect, write bytes, read lines with a generous deadline.
class RawClient {
 public:
  explicit RawClient(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.copy(address.sun_path, sizeof(address.sun_path) - 1);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~RawClient() { close(); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  bool connected() const { return connected_; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void shutdown_write() { ::shutdown(fd_, SHUT_WR); }
  bool send(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  // The next line without its newline; "" on EOF or after 10 s without one.
  std::string line() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (;;) {
      const auto newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        std::string out = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return out;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      pollfd waiting{fd_, POLLIN, 0};
      if (left.count() <= 0 || ::poll(&waiting, 1, static_cast<int>(left.count())) <= 0) return "";
      char chunk[4096];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  nlohmann::json object() {
    const std::string text = line();
    return text.empty() ? nlohmann::json() : nlohmann::json::parse(text, nullptr, false);
  }
  // Whole lines received and not yet read: in this client's buffer and in the kernel's.
  std::size_t lines_waiting() {
    int queued = 0;
    ::ioctl(fd_, FIONREAD, &queued);
    std::string peeked(static_cast<std::size_t>(queued), '\0');
    const ssize_t n = queued > 0 ? ::recv(fd_, peeked.data(), peeked.size(), MSG_PEEK) : 0;
    peeked.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return static_cast<std::size_t>(std::count(buffer_.begin(), buffer_.end(), '\n') +
                                    std::count(peeked.begin(), peeked.end(), '\n'));
  }
  // True once the server has closed the connection (EOF), waiting up to 10 s.
  bool closed_by_server() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd waiting{fd_, POLLIN, 0};
      if (::poll(&waiting, 1, 100) > 0) {
        char chunk[4096];
        const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
        if (n <= 0) return true;
      }
    }
    return false;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string buffer_;
};

// A fake daemon at the socket level, for commands the real server may not parse yet: it accepts
// connections one after the other, keeps every line it receives and answers each with
// `answer(line)` (a JSON object, sent as one line).
class LineServer {
 public:
  using Answer = std::function<nlohmann::json(const std::string& line)>;

  LineServer(const std::string& path, Answer answer) : answer_(std::move(answer)) {
    listener_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.copy(address.sun_path, sizeof(address.sun_path) - 1);
    listening_ = ::bind(listener_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
                 ::listen(listener_, 4) == 0;
    if (listening_) thread_ = std::thread([this] { serve(); });
  }
  ~LineServer() {
    stopping_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(listener_);
  }
  LineServer(const LineServer&) = delete;
  LineServer& operator=(const LineServer&) = delete;

  bool listening() const { return listening_; }
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 private:
  // Waits up to 50 ms for `fd` to be readable, so that the destructor's stop is seen.
  bool readable(int fd) {
    pollfd waiting{fd, POLLIN, 0};
    return ::poll(&waiting, 1, 50) > 0;
  }
  void serve() {
    while (!stopping_) {
      if (!readable(listener_)) continue;
      const int connection = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
      if (connection < 0) continue;
      std::string buffer;
      while (!stopping_) {
        if (!readable(connection)) continue;
        char chunk[65536];
        const ssize_t n = ::recv(connection, chunk, sizeof chunk, 0);
        if (n <= 0) break;
        buffer.append(chunk, static_cast<std::size_t>(n));
        for (auto newline = buffer.find('\n'); newline != std::string::npos;
             newline = buffer.find('\n')) {
          const std::string line = buffer.substr(0, newline);
          buffer.erase(0, newline + 1);
          {
            std::lock_guard<std::mutex> lock(mutex_);
            lines_.push_back(line);
          }
          const std::string reply = answer_(line).dump() + "\n";
          // A reply that cannot be sent shows in the test as the client's error.
          (void)::send(connection, reply.data(), reply.size(), MSG_NOSIGNAL);
        }
      }
      ::close(connection);
    }
  }

  Answer answer_;
  int listener_ = -1;
  bool listening_ = false;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::vector<std::string> lines_;
  std::thread thread_;
};

// Polls `condition` every 10 ms for up to 10 s (a deadline for progress, not a timing assertion).
template <class Condition>
bool eventually(Condition condition) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

}  // namespace bytewrist::ipc::testing_support
