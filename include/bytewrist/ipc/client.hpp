// A client of the daemon's socket (docs/protocol.md): one connection, one request at a time, each
// answered by one reply. A reply with "ok": false becomes a `refused` error carrying the daemon's
// message; a daemon that cannot be reached, hangs up or does not answer in time is `unreachable`.
#pragma once

#include <array>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "bytewrist/base/expected.hpp"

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
  // The reply says whether the daemon clamped the target ("clamped", "rpy").
  Expected<nlohmann::json, ClientError> set(const std::array<double, 3>& rpy);
  Expected<nlohmann::json, ClientError> enable();
  Expected<nlohmann::json, ClientError> disable();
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
