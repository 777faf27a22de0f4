// Where bytewristctl looks when a verb is given no --config or no --socket. An installed
// bytewristctl never reads a source tree: its defaults are the files its package installs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "verbs.hpp"

namespace bytewrist::ctl {

// The example configurations tried, in order, when no --config is given. Run as
// ROOT/usr/bin/bytewristctl (the .deb's layout, installed at / or extracted under any ROOT): only
// ROOT/etc/bytewrist/example.yaml. Run from anywhere else: /etc/bytewrist/example.yaml, and then,
// for the program in its own build tree, the example that build made for the package
// (BUILD/example.yaml), so that a build with nothing installed still has one.
std::vector<std::string> example_config_candidates();

// The first of example_config_candidates() that exists.
std::optional<std::string> example_config_path();

// The configuration of the offline and bus verbs: --config, else example_config_path(); without
// either, a VerbError (exit 78) naming every path tried.
std::string config_path(const CommonOptions& common);

// --config, else example_config_path(): for a verb that has a fallback of its own.
std::optional<std::string> optional_config_path(const CommonOptions& common);

// The daemon's socket: --socket; else --wrist's (/run/bytewrist/NAME.sock); else the ipc.socket of
// --config; else $BYTEWRIST_SOCKET; else the ipc.socket of example_config_path() if there is one,
// else /run/bytewrist/bytewrist.sock, and after that, where it is no socket, the one socket in
// /run/bytewrist if there is exactly one (ipc::default_socket_candidates). In the order to try.
std::vector<std::string> socket_candidates(const CommonOptions& common);

// The first of socket_candidates() that is a socket, else the first.
std::string socket_path(const CommonOptions& common);

}  // namespace bytewrist::ctl
