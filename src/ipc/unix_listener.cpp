#include "unix_listener.hpp"

#include <fcntl.h>
#include <grp.h>
#include <stdio.h>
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

namespace {

// The socket is bound in a private directory beside its path (0700, this process's), given its mode
// and group there and renamed into place: at its path it appears whole, and no step acts by a path
// that someone else could turn into a symlink.
class PrivateBinding {
 public:
  explicit PrivateBinding(const std::string& path) {
    const auto slash = path.rfind('/');
    directory_ = (slash == std::string::npos ? std::string(".") : path.substr(0, slash)) +
                 "/.bytewrist-XXXXXX";
  }
  ~PrivateBinding() {
    if (!file_.empty()) ::unlink(file_.c_str());
    if (made_) ::rmdir(directory_.c_str());
  }
  PrivateBinding(const PrivateBinding&) = delete;
  PrivateBinding& operator=(const PrivateBinding&) = delete;

  // The socket's name inside the private directory, made now; "" with errno set if it cannot be.
  std::string make() {
    if (directory_.size() + 2 >= sizeof(sockaddr_un{}.sun_path)) {
      errno = ENAMETOOLONG;
      return {};
    }
    made_ = ::mkdtemp(directory_.data()) != nullptr;
    return made_ ? directory_ + "/s" : std::string();
  }
  void bound(const std::string& file) { file_ = file; }
  // Into place; fails (EEXIST) rather than replace what appeared at `path` since it was checked.
  bool move_to(const std::string& path) {
    int moved = ::renameat2(AT_FDCWD, file_.c_str(), AT_FDCWD, path.c_str(), RENAME_NOREPLACE);
    if (moved != 0 && errno == EINVAL) {  // a file system without the flag: bind's own check
      moved = ::rename(file_.c_str(), path.c_str());
    }
    if (moved == 0) file_.clear();
    return moved == 0;
  }

 private:
  std::string directory_;
  std::string file_;
  bool made_ = false;
};

}  // namespace

Expected<Listener, ServerError> open_listener(const ServerOptions& options) {
  const std::string& path = options.path;
  if (path.empty() || path.size() >= sizeof(sockaddr_un{}.sun_path)) {
    return unexpected(ServerError{.code = ServerErrc::kBadPath, .subject = path});
  }
  if (auto cleared = clear_stale_socket(path); !cleared) return unexpected(cleared.error());

  PrivateBinding binding(path);
  const std::string file = binding.make();
  if (file.empty()) return failure("cannot make a private directory beside " + path, errno);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return failure("cannot create a Unix socket", errno);
  auto fail_closed = [&](Unexpected<ServerError> error) {
    ::close(fd);
    return error;
  };
  const sockaddr_un address = address_of(file);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    return fail_closed(failure("cannot bind " + path, errno));
  }
  binding.bound(file);
  if (::chmod(file.c_str(), options.mode) != 0) {
    return fail_closed(failure("cannot set the mode of " + path, errno));
  }
  if (auto grouped = apply_group(file, options.group); !grouped) {
    return fail_closed(unexpected(grouped.error()));
  }
  if (::listen(fd, SOMAXCONN) != 0) return fail_closed(failure("cannot listen on " + path, errno));
  struct stat info {};
  if (::lstat(file.c_str(), &info) != 0) {
    return fail_closed(failure("cannot inspect " + path, errno));
  }
  if (!binding.move_to(path)) {
    if (errno == EEXIST) {
      return fail_closed(
          unexpected(ServerError{.code = ServerErrc::kAlreadyServed, .subject = path}));
    }
    return fail_closed(failure("cannot move the socket into place at " + path, errno));
  }
  return Listener{fd, info.st_ino};
}

}  // namespace bytewrist::ipc
