#include "bytewrist/can/interface_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bytewrist/robstride/interface_address.hpp"

namespace bytewrist::can {
namespace {

std::string lock_key(const std::string& interface) {
  auto address = robstride::parse_interface_address(interface);
  if (!address || address->kind == robstride::InterfaceAddress::Kind::socketcan) return interface;
  std::error_code error;
  const auto real = std::filesystem::canonical(address->name, error);
  return std::string(robstride::kUsbModulePrefix) + (error ? address->name : real.string());
}

std::string join(const std::string& directory, const std::string& name) {
  return directory + "/" + name;
}

// Whether some process holds an flock on `path` (an existing, readable file).
bool held(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool taken = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return taken;
}

LockHolder read_holder(const std::string& path) {
  LockHolder holder;
  holder.file = path;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "pid") holder.pid = std::strtol(value.c_str(), nullptr, 10);
    if (key == "socket") holder.socket = value;
    if (key == "config") holder.config = value;
  }
  return holder;
}

}  // namespace

std::string lock_file_name(const std::string& interface) {
  std::string name = "can-";
  for (char c : lock_key(interface)) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '-' || c == '.';
    name += plain ? c : '_';
  }
  return name + ".lock";
}

std::vector<std::string> lock_directories() {
  if (const char* forced = std::getenv("BYTEWRIST_LOCK_DIR"); forced && *forced) return {forced};
  std::vector<std::string> directories{"/run/bytewrist"};
  if (const char* runtime = std::getenv("XDG_RUNTIME_DIR"); runtime && *runtime) {
    directories.emplace_back(runtime);
  }
  directories.emplace_back("/tmp");
  return directories;
}

Expected<InterfaceLock, std::string> InterfaceLock::acquire(const std::string& interface,
                                                            const LockHolder& self) {
  if (auto holder = find_lock_holder(interface)) {
    return unexpected("another bytewristd (pid " + std::to_string(holder->pid) + ") holds " +
                      interface + " (" + holder->file + ")");
  }
  const std::string name = lock_file_name(interface);
  for (const std::string& directory : lock_directories()) {
    const std::string path = join(directory, name);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      return unexpected("another bytewristd holds " + interface + " (" + path + ")");
    }
    std::ostringstream text;
    text << "pid=" << ::getpid() << "\nsocket=" << self.socket << "\nconfig=" << self.config
         << "\ninterface=" << interface << "\n";
    const std::string body = text.str();
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, body.data(), body.size(), 0) < 0) {
      ::close(fd);
      continue;
    }
    return InterfaceLock(fd, path);
  }
  return unexpected("no writable directory for the lock of " + interface);
}

InterfaceLock::InterfaceLock(InterfaceLock&& other) noexcept
    : fd_(other.fd_), file_(std::move(other.file_)) {
  other.fd_ = -1;
}

InterfaceLock::~InterfaceLock() {
  if (fd_ >= 0) ::close(fd_);  // the kernel releases the flock; the file may stay
}

std::optional<LockHolder> find_lock_holder(const std::string& interface) {
  const std::string name = lock_file_name(interface);
  for (const std::string& directory : lock_directories()) {
    const std::string path = join(directory, name);
    if (held(path)) return read_holder(path);
  }
  return std::nullopt;
}

}  // namespace bytewrist::can
