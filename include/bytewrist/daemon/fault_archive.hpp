// Where the flight-recorder dumps go and how many stay: each fault's dump in a file of its own
// beside the configured path, named for the UTC time it was taken, the newest `keep` kept.
// recorder.path "flight-recorder.csv" in /var/lib/bytewrist/left gives
// /var/lib/bytewrist/left/flight-recorder-20261224T051203.120Z.csv.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace bytewrist::daemon {

class FaultArchive {
 public:
  // `configured`: recorder.path. A relative one is in `state_directory` (systemd's
  // $STATE_DIRECTORY, one per instance) when there is one, else in the working directory.
  FaultArchive(const std::string& configured, const char* state_directory, std::size_t keep);

  // The file for a dump taken at `when`, never one that exists (a later millisecond if it does).
  std::string next_path(std::chrono::system_clock::time_point when) const;
  // The dumps in the directory, oldest first.
  std::vector<std::string> dumps() const;
  // Removes all but the newest `keep`; returns the files removed.
  std::vector<std::string> prune() const;

  const std::string& base() const noexcept { return base_; }

 private:
  std::string name_at(std::chrono::system_clock::time_point when) const;
  bool is_dump_name(const std::string& name) const;

  std::string base_;       // the resolved recorder.path
  std::string directory_;  // its directory
  std::string stem_;       // its file name before the extension, e.g. "flight-recorder"
  std::string extension_;  // e.g. ".csv"
  std::size_t keep_;
};

}  // namespace bytewrist::daemon
