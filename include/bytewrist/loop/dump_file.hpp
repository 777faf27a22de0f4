// Writing a flight-recorder dump so that no half-written dump is ever found and nothing but the
// dump is touched: a new temporary beside it (created exclusively, never through a symlink), mode
// 0640, synced to the disk, then renamed over the dump (a symlink there is replaced, not followed)
// and the directory synced.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/loop/status_record.hpp"

namespace bytewrist::loop {

enum class DumpErrc : std::uint8_t {
  kCannotOpen,    // the temporary file cannot be created
  kWriteFailed,   // writing or syncing it failed (disk full, I/O error)
  kCannotRename,  // it cannot replace the dump file
};

struct DumpError {
  DumpErrc code = DumpErrc::kCannotOpen;
  std::string path{};       // the dump file asked for
  std::string temporary{};  // the file written first
  int sys_errno = 0;

  // e.g. "cannot write /var/lib/bytewrist/left/flight-recorder.csv.Xa12bQ: No space left on device"
  std::string message() const;
};

// The samples as the recorder's CSV (header, one row each) at `path`.
Status<DumpError> write_dump_file(const std::string& path,
                                  const std::vector<StatusRecord>& samples);

}  // namespace bytewrist::loop
