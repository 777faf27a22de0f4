// The lock a bytewristd holds on its CAN interface, so that the bus verbs of bytewristctl see that
// a daemon drives the motors there and refuse to talk to them behind its back. One file per
// interface (an flock, released by the kernel when the daemon dies), in the first writable of:
// $BYTEWRIST_LOCK_DIR, /run/bytewrist, $XDG_RUNTIME_DIR, /tmp. The file says who holds it.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::can {

// Who holds an interface: what the daemon wrote into its lock file.
struct LockHolder {
  long pid = 0;
  std::string socket;  // the daemon's socket path
  std::string config;  // its config file
  std::string file;    // the lock file
};

// The lock file's name for an interface string: a serial device by its real path, so that a
// /dev/serial/by-id link and its /dev/ttyUSB0 are one lock.
std::string lock_file_name(const std::string& interface);

// The directories searched, in order.
std::vector<std::string> lock_directories();

class InterfaceLock {
 public:
  // Takes the interface's lock in the first directory that allows it; an error says why none did
  // (another holder named, or no directory writable).
  static Expected<InterfaceLock, std::string> acquire(const std::string& interface,
                                                      const LockHolder& self);
  InterfaceLock(InterfaceLock&& other) noexcept;
  InterfaceLock& operator=(InterfaceLock&&) = delete;
  InterfaceLock(const InterfaceLock&) = delete;
  ~InterfaceLock();
  const std::string& file() const { return file_; }

 private:
  InterfaceLock(int fd, std::string file) : fd_(fd), file_(std::move(file)) {}
  int fd_ = -1;
  std::string file_;
};

// The daemon holding `interface` now, if any.
std::optional<LockHolder> find_lock_holder(const std::string& interface);

}  // namespace bytewrist::can
