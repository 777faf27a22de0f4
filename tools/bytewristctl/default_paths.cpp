// bytewristctl's default configuration and socket, found from the running program's own location.
#include "default_paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "bytewrist/config/config.hpp"
#include "bytewrist/config/loader.hpp"

namespace bytewrist::ctl {
namespace {

namespace fs = std::filesystem;

std::string ipc_socket_of(const std::string& path) {
  const auto config = config::load_config_file(path);
  if (!config) {
    throw VerbError(kExitConfig, path + ": " + config.error().what() + " (or give --socket PATH)");
  }
  return config->ipc.socket;
}

}  // namespace

std::string installed_config_path() {
  const fs::path installed = BYTEWRIST_EXAMPLE_CONFIG;
  std::error_code error;
  const fs::path program = fs::read_symlink("/proc/self/exe", error);
  if (error) return installed;
  // The .deb installs the programs into usr/bin below the root it is installed or extracted at.
  const fs::path bin_dir = program.parent_path();
  const fs::path usr_dir = bin_dir.parent_path();
  if (bin_dir.filename() != "bin" || usr_dir.filename() != "usr") return installed;
  return (usr_dir.parent_path() / installed.relative_path()).string();
}

std::string config_path(const CommonOptions& common) {
  return common.config_path.empty() ? installed_config_path() : common.config_path;
}

std::string socket_path(const CommonOptions& common) {
  if (!common.socket.empty()) return common.socket;
  if (!common.config_path.empty()) return ipc_socket_of(common.config_path);
  if (const char* from_environment = std::getenv("BYTEWRIST_SOCKET");
      from_environment != nullptr && *from_environment != '\0') {
    return from_environment;
  }
  const std::string installed = installed_config_path();
  std::error_code error;
  if (fs::exists(installed, error)) return ipc_socket_of(installed);
  return config::IpcConfig{}.socket;
}

}  // namespace bytewrist::ctl
