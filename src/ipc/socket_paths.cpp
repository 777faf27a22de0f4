#include "bytewrist/ipc/socket_paths.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace bytewrist::ipc {
namespace {

bool is_socket(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 && S_ISSOCK(info.st_mode);
}

}  // namespace

std::string wrist_socket(std::string_view wrist) {
  return std::string(kRunDirectory) + "/" + std::string(wrist) + ".sock";
}

std::vector<std::string> served_sockets(const std::string& directory) {
  std::vector<std::string> out;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    if (entry.path().extension() == ".sock" && is_socket(entry.path().string())) {
      out.push_back(entry.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> default_socket_candidates(const std::string& preferred,
                                                   const std::string& directory) {
  std::vector<std::string> out{preferred};
  if (is_socket(preferred)) return out;
  const std::vector<std::string> served = served_sockets(directory);
  if (served.size() == 1 && served.front() != preferred) out.push_back(served.front());
  return out;
}

std::string paths_tried(const std::vector<std::string>& paths) {
  std::string out;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == paths.size() ? " or " : ", ") + paths[i];
  }
  return out;
}

Expected<Client, ClientError> connect_first(const std::vector<std::string>& candidates,
                                            std::chrono::milliseconds timeout) {
  if (candidates.empty()) {
    return unexpected(ClientError{ClientError::Kind::unreachable, "no socket path to try"});
  }
  auto client = Client::connect(candidates.front(), timeout);
  for (std::size_t i = 1; !client && i < candidates.size(); ++i) {
    client = Client::connect(candidates[i], timeout);
  }
  if (!client && candidates.size() > 1) {
    return unexpected(ClientError{
        ClientError::Kind::unreachable,
        "no daemon at " + paths_tried(candidates) + " (last: " + client.error().message + ")"});
  }
  return client;
}

Expected<Client, ClientError> connect_to_wrist(std::string_view wrist,
                                               std::chrono::milliseconds timeout) {
  if (!wrist.empty()) return Client::connect(wrist_socket(wrist), timeout);
  if (const char* from_environment = std::getenv("BYTEWRIST_SOCKET");
      from_environment != nullptr && *from_environment != '\0') {
    return Client::connect(from_environment, timeout);
  }
  return connect_first(default_socket_candidates(std::string(kFallbackSocket)), timeout);
}

}  // namespace bytewrist::ipc
