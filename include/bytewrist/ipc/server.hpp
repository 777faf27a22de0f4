// The daemon's socket server: a Unix stream socket served on its own, non-real-time thread (epoll),
// newline-delimited JSON, one reply per request, many clients at once. It never blocks on a client,
// and no client has the thread to itself: each gets one read of at most 4 KiB a round, its replies
// sent in one write. A subscriber that does not keep up gets no backlog and no write into its full
// socket: once it has read what it was sent, the newest status. A client whose replies pile up
// unread beyond max_output is dropped. It calls into the daemon only through RequestHandler,
// always from its own thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/ipc/reply.hpp"
#include "bytewrist/ipc/request.hpp"

namespace bytewrist::ipc {

// The daemon's side. Both are called on the server thread only, one call at a time; they must not
// block for long (the daemon hands requests to its loop without locks the loop can wait on).
class RequestHandler {
 public:
  virtual ~RequestHandler() = default;
  // set, enable, disable, clear_fault (status and subscribe are answered from snapshot()).
  virtual Reply handle(const Request& request) = 0;
  // The newest status object, for status replies and subscriptions.
  virtual nlohmann::json snapshot() = 0;
};

struct ServerOptions {
  std::string path;      // socket file
  unsigned mode = 0660;  // socket file mode
  std::string group;     // socket file group; "" = leave as created
  int max_clients = 64;  // one more is told so and closed
  // Longer: an error reply, then the connection is closed. A line whose top-level "cmd" is
  // "trajectory" within its first max_line bytes may be up to max_trajectory_line.
  std::size_t max_line = kMaxRequestLine;
  std::size_t max_trajectory_line = kMaxTrajectoryLine;
  std::size_t max_output = 1u << 20;  // per-client unsent replies; beyond: the client is dropped
};

enum class ServerErrc : std::uint8_t {
  kBadPath,        // the socket path is empty or longer than a sockaddr_un holds
  kNotASocket,     // a file that is not a socket is in the way: not removed
  kAlreadyServed,  // a live server answers on the path (another daemon)
  kUnknownGroup,   // no group of that name
  kSystemCall,     // a system call failed: `step` says at what, sys_errno why
};

struct ServerError {
  ServerErrc code = ServerErrc::kSystemCall;
  std::string subject{};  // the socket path, or the group for kUnknownGroup
  std::string step{};     // kSystemCall: e.g. "cannot bind /run/bytewrist/bytewrist.sock"
  int sys_errno = 0;

  // e.g. "another daemon is listening on /run/bytewrist/bytewrist.sock"
  std::string message() const;
};

class Server {
 public:
  // Binds the socket (removing a stale socket file first; refusing if a live server answers there
  // or the path is not a socket), applies mode and group, and starts the server thread.
  static Expected<std::unique_ptr<Server>, ServerError> start(ServerOptions options,
                                                              RequestHandler& handler);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Closes every connection, stops the thread and removes the socket file. Idempotent; call it from
  // any thread but the server's own (not from inside a RequestHandler call).
  void stop();

  std::size_t client_count() const;

  struct Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace bytewrist::ipc
