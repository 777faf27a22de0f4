// bytewristd as a library call: load and check the config, open the bus, start the motors up (fail
// closed), then run the real-time loop, the socket server, the service monitor (logging,
// flight-recorder dumps, systemd notifications) and the signal handling until SIGTERM/SIGINT has
// stopped the motors.
#pragma once

#include <optional>
#include <string>

namespace bytewrist::daemon {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // start-up refused (missing motor, implausible pose, ...)
// Stopped on request (SIGTERM/SIGINT), but a motor did not confirm it left run mode: not a crash to
// restart from (systemd's restart unit skips it), a wrist for its owner to look at.
inline constexpr int kExitStopUnconfirmed = 2;
inline constexpr int kExitUsage = 64;  // EX_USAGE
inline constexpr int kExitUnavailable =
    69;                                 // EX_UNAVAILABLE: the bus or the socket cannot be opened
inline constexpr int kExitConfig = 78;  // EX_CONFIG

struct DaemonOptions {
  std::string config_path;
  std::optional<std::string> socket_path;  // overrides ipc.socket
};

int run_daemon(const DaemonOptions& options);

}  // namespace bytewrist::daemon
