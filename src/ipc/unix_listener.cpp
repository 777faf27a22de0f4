#include "unix_listener.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace bytewrist::ipc {
namespace {

Unexpected<ServerError> failure(const std::string& step, int error_number) {
  return unexpected(
      ServerError{.code = ServerErrc::kSystemCall, .step = step, .sys_errno = error_number});
}

sockaddr_un address_of(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// A socket file left by a daemon that died is removed; one a live server answers on is not ours.
Status<ServerError> clear_stale_socket(const std::string& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) return Ok{};
    return failure("cannot inspect " + path, errno);
  }
  if (!S_ISSOCK(info.st_mode)) {
    return unexpected(ServerError{.code = ServerErrc::kNotASocket, .subject = path});
  }
  const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (probe < 0) return failure("cannot create a Unix socket", errno);
  const sockaddr_un address = address_of(path);
  const int connected =
      ::connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int connect_errno = errno;
  ::close(probe);
  if (connected == 0) {
    return unexpected(ServerError{.code = ServerErrc::kAlreadyServed, .subject = path});
  }
  if (connect_errno != ECONNREFUSED) return failure("cannot probe " + path, connect_errno);
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    return failure("cannot remove the stale socket " + path, errno);
  }
  return Ok{};
}

Status<ServerError> apply_group(const std::string& path, const std::string& group) {
  if (group.empty()) return Ok{};
  std::vector<char> buffer(16384);
  struct group entry {};
  struct group* found = nullptr;
  const int error = ::getgrnam_r(group.c_str(), &entry, buffer.data(), buffer.size(), &found);
  if (error != 0) return failure("cannot look up group " + group, error);
  if (found == nullptr)
    return unexpected(ServerError{.code = ServerErrc::kUnknownGroup, .subject = group});
  if (::chown(path.c_str(), static_cast<uid_t>(-1), found->gr_gid) != 0) {
    return failure("cannot give " + path + " to group " + group, errno);
  }
  return Ok{};
}

}  // namespace

std::string ServerError::message() const {
  switch (code) {
    case ServerErrc::kBadPath:
      return "socket path must be 1 to " + std::to_string(sizeof(sockaddr_un{}.sun_path) - 1) +
             " characters: \"" + subject + "\"";
    case ServerErrc::kNotASocket:
      return subject + " exists and is not a socket; not removing it";
    case ServerErrc::kAlreadyServed:
      return "another daemon is listening on " + subject;
    case ServerErrc::kUnknownGroup:
      return "unknown group \"" + subject + "\"";
    case ServerErrc::kSystemCall:
      return step + ": " + std::strerror(sys_errno);
  }
  return "server error";
}

Expected<Listener, ServerError> open_listener(const ServerOptions& options) {
  const std::string& path = options.path;
  if (path.empty() || path.size() >= sizeof(sockaddr_un{}.sun_path)) {
    return unexpected(ServerError{.code = ServerErrc::kBadPath, .subject = path});
  }
  if (auto cleared = clear_stale_socket(path); !cleared) return unexpected(cleared.error());

  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return failure("cannot create a Unix socket", errno);
  const sockaddr_un address = address_of(path);
  auto fail_closed = [&](Unexpected<ServerError> error) {
    ::close(fd);
    return error;
  };
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    return fail_closed(failure("cannot bind " + path, errno));
  }
  // The directory's permissions guard the moment between bind() and chmod().
  if (::chmod(path.c_str(), options.mode) != 0) {
    const int error = errno;
    ::unlink(path.c_str());
    return fail_closed(failure("cannot set the mode of " + path, error));
  }
  if (auto grouped = apply_group(path, options.group); !grouped) {
    ::unlink(path.c_str());
    return fail_closed(unexpected(grouped.error()));
  }
  if (::listen(fd, SOMAXCONN) != 0) {
    const int error = errno;
    ::unlink(path.c_str());
    return fail_closed(failure("cannot listen on " + path, error));
  }
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    const int error = errno;
    ::unlink(path.c_str());
    return fail_closed(failure("cannot inspect " + path, error));
  }
  return Listener{fd, info.st_ino};
}

}  // namespace bytewrist::ipc
