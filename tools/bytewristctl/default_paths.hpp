// Where bytewristctl looks when a verb is given no --config or no --socket. An installed
// bytewristctl never reads a source tree: its defaults are the files its package installs.
#pragma once

#include <string>

#include "verbs.hpp"

namespace bytewrist::ctl {

// The example configuration the package installs. Run as ROOT/usr/bin/bytewristctl (the .deb's
// layout, installed at / or extracted under any ROOT) it is ROOT/etc/bytewrist/example.yaml; run
// from anywhere else (another install prefix, the build tree) it is /etc/bytewrist/example.yaml.
std::string installed_config_path();

// The configuration of the offline and bus verbs: --config, else installed_config_path().
std::string config_path(const CommonOptions& common);

// The daemon's socket: --socket; else the ipc.socket of --config; else $BYTEWRIST_SOCKET; else the
// ipc.socket of installed_config_path() if that file exists; else /run/bytewrist/bytewrist.sock.
std::string socket_path(const CommonOptions& common);

}  // namespace bytewrist::ctl
