// The stack of each of bytewristd's threads. With memory locked each one is faulted in and locked
// whole, so each is sized for its thread's deepest call with at least 4x margin, not the 8 MB
// default. Deepest use measured in user-mode Linux on vcan (each stack filled with a pattern at
// the thread's start, the untouched rest counted at its end; thread descriptor and TLS included)
// over start-up, enable, a streamed circle, set and status requests, requests nested 2000 deep
// and over-long, a subscription, a motor_silent fault with its flight-recorder dump, SIGTERM.
#pragma once

#include <cstddef>

namespace bytewrist::daemon {

// The control loop, pre-faulted: 9.3 KB measured (cycles, the fault, the stop). 128 KiB rather
// than 4x (37 KB): headroom for batches of CAN frames kept on the stack.
inline constexpr std::size_t kLoopStack = 128 * 1024;
// The service monitor (log, systemd, the copy of the flight recorder) and the dump writer (the CSV
// dump): 10.2 KB measured when one thread did both (the fault log and the CSV dump).
inline constexpr std::size_t kServiceMonitorStack = 64 * 1024;
inline constexpr std::size_t kDumpWriterStack = 64 * 1024;
// SIGTERM/SIGINT: 8.5 KB measured (its log line).
inline constexpr std::size_t kSignalWatcherStack = 64 * 1024;
// Threads started outside the daemon module: the socket server's, 18.4 KB measured (its 4 KB read
// buffer, JSON parsing and replies).
inline constexpr std::size_t kDefaultStack = 128 * 1024;
// The heap kept for the socket thread's requests: the largest trajectory request (a 512 KiB line)
// with its parsed tree fits with room.
inline constexpr std::size_t kRequestHeap = 4 * 1024 * 1024;

}  // namespace bytewrist::daemon
