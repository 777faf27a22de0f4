// bytewristctl's default configuration and socket, found from the running program's own location.
#include "default_paths.hpp"

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "bytewrist/config/config.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/ipc/socket_paths.hpp"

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

bool same_folder(const fs::path& a, const fs::path& b) {
  std::error_code error;
  return fs::equivalent(a, b, error) && !error;
}

}  // namespace

std::vector<std::string> example_config_candidates() {
  const fs::path installed = BYTEWRIST_EXAMPLE_CONFIG;
  std::error_code error;
  const fs::path program = fs::read_symlink("/proc/self/exe", error);
  if (error) return {installed.string()};
  // The .deb installs the programs into usr/bin below the root it is installed or extracted at.
  const fs::path bin_dir = program.parent_path();
  const fs::path usr_dir = bin_dir.parent_path();
  if (bin_dir.filename() == "bin" && usr_dir.filename() == "usr") {
    return {(usr_dir.parent_path() / installed.relative_path()).string()};
  }
  if (same_folder(bin_dir, BYTEWRIST_BUILD_PROGRAM_DIR)) {
    return {installed.string(), BYTEWRIST_BUILD_EXAMPLE_CONFIG};
  }
  return {installed.string()};
}

std::optional<std::string> example_config_path() {
  for (const std::string& candidate : example_config_candidates()) {
    std::error_code error;
    if (fs::exists(candidate, error)) return candidate;
  }
  return std::nullopt;
}

std::optional<std::string> optional_config_path(const CommonOptions& common) {
  if (!common.config_path.empty()) return common.config_path;
  return example_config_path();
}

std::string config_path(const CommonOptions& common) {
  if (auto path = optional_config_path(common)) return *path;
  std::string tried;
  for (const std::string& candidate : example_config_candidates()) {
    tried += (tried.empty() ? "" : ", ") + candidate;
  }
  throw VerbError(kExitConfig, "no --config given and no example configuration found (tried " +
                                   tried + "): give --config FILE");
}

std::vector<std::string> socket_candidates(const CommonOptions& common) {
  if (!common.socket.empty()) return {common.socket};
  if (!common.wrist.empty()) {
    if (common.wrist.find('/') != std::string::npos) {
      throw VerbError(kExitError, "--wrist takes an instance name such as left, not a path");
    }
    return {ipc::wrist_socket(common.wrist)};
  }
  if (!common.config_path.empty()) return {ipc_socket_of(common.config_path)};
  if (const char* from_environment = std::getenv("BYTEWRIST_SOCKET");
      from_environment != nullptr && *from_environment != '\0') {
    return {from_environment};
  }
  const auto example = example_config_path();
  return ipc::default_socket_candidates(example ? ipc_socket_of(*example)
                                                : config::IpcConfig{}.socket);
}

std::string socket_path(const CommonOptions& common) {
  const std::vector<std::string> candidates = socket_candidates(common);
  for (const std::string& candidate : candidates) {
    struct stat info {};
    if (::stat(candidate.c_str(), &info) == 0 && S_ISSOCK(info.st_mode)) return candidate;
  }
  return candidates.front();
}

}  // namespace bytewrist::ctl
