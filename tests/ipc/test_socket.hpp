// Helpers for the IPC tests: a temp directory for socket files, a fake daemon handler, and a raw
// line-oriented client that can misbehave on purpose.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <poll.h>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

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
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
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
