// Where a client looks for a daemon (docs/clients.md, "Which daemon"). The service unit
// bytewrist@WRIST serves /run/bytewrist/WRIST.sock; a daemon started by hand serves its config's
// ipc.socket (the shipped config: /run/bytewrist/bytewrist.sock).
#pragma once

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/ipc/client.hpp"

namespace bytewrist::ipc {

inline constexpr std::string_view kRunDirectory = "/run/bytewrist";
inline constexpr std::string_view kFallbackSocket = "/run/bytewrist/bytewrist.sock";

// The socket of the wrist instance WRIST (bytewrist@WRIST): /run/bytewrist/WRIST.sock.
std::string wrist_socket(std::string_view wrist);

// The socket files in `directory`, sorted: the daemons running there (a stale file is listed too).
std::vector<std::string> served_sockets(const std::string& directory = std::string(kRunDirectory));

// The paths to try, in order, for a default that nobody chose: `preferred` (e.g. the installed
// config's ipc.socket), then, when that is no socket and exactly one socket is in `directory`, that
// one (a robot with one wrist finds it whatever its instance is called).
std::vector<std::string> default_socket_candidates(
    const std::string& preferred, const std::string& directory = std::string(kRunDirectory));

// "A, B or C": the paths tried, for a message that names them.
std::string paths_tried(const std::vector<std::string>& paths);

// A connection to the first of `candidates` that answers; when none does, `unreachable` naming
// every path tried.
Expected<Client, ClientError> connect_first(
    const std::vector<std::string>& candidates,
    std::chrono::milliseconds timeout = Client::kDefaultTimeout);

// A connection to the wrist instance `wrist` (bytewrist@WRIST); "" = the default:
// $BYTEWRIST_SOCKET, else /run/bytewrist/bytewrist.sock, else the one socket in /run/bytewrist.
Expected<Client, ClientError> connect_to_wrist(
    std::string_view wrist = {}, std::chrono::milliseconds timeout = Client::kDefaultTimeout);

}  // namespace bytewrist::ipc
