// Creating the listening Unix socket file: stale-file removal, a refusal when a live server already
// answers there, file mode and group (set in a private directory before the file is moved to its
// path).
#pragma once

#include <sys/types.h>

#include <string>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/ipc/server.hpp"

namespace bytewrist::ipc {

struct Listener {
  int fd = -1;      // non-blocking, close-on-exec, listening
  ino_t inode = 0;  // of the socket file, so stop() removes only its own file
};

Expected<Listener, ServerError> open_listener(const ServerOptions& options);

}  // namespace bytewrist::ipc
