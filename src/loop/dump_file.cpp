#include "bytewrist/loop/dump_file.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "bytewrist/loop/flight_recorder.hpp"

namespace bytewrist::loop {

namespace {

constexpr std::size_t kWriteChunk = 64 * 1024;

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool write_csv(int fd, const std::vector<StatusRecord>& samples) {
  std::string chunk = FlightRecorder::csv_header();
  for (const StatusRecord& s : samples) {
    chunk += FlightRecorder::csv_row(s);
    if (chunk.size() >= kWriteChunk) {
      if (!write_all(fd, chunk)) return false;
      chunk.clear();
    }
  }
  return write_all(fd, chunk);
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

std::string DumpError::message() const {
  const std::string reason = sys_errno != 0 ? std::string(": ") + std::strerror(sys_errno) : "";
  switch (code) {
    case DumpErrc::kCannotOpen:
      return "cannot create a temporary file beside " + path + reason;
    case DumpErrc::kWriteFailed:
      return "writing " + temporary + " failed" + reason;
    case DumpErrc::kCannotRename:
      return "cannot rename " + temporary + " to " + path + reason;
  }
  return "cannot dump the flight recorder to " + path;
}

Status<DumpError> write_dump_file(const std::string& path,
                                  const std::vector<StatusRecord>& samples) {
  std::string temporary = path + ".XXXXXX";
  // mkostemp creates with O_CREAT | O_EXCL: a name someone placed there, symlink or file, fails
  // the call instead of being written through.
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0) {
    return unexpected(DumpError{DumpErrc::kCannotOpen, path, {}, errno});
  }
  bool written = ::fchmod(fd, 0640) == 0 && write_csv(fd, samples) && ::fsync(fd) == 0;
  int saved = errno;
  if (::close(fd) != 0 && written) {
    written = false;
    saved = errno;
  }
  if (!written) {
    ::unlink(temporary.c_str());
    return unexpected(DumpError{DumpErrc::kWriteFailed, path, temporary, saved});
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    saved = errno;
    ::unlink(temporary.c_str());
    return unexpected(DumpError{DumpErrc::kCannotRename, path, temporary, saved});
  }
  // The rename is durable only once the directory is synced.
  if (const int dir = ::open(directory_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return Ok{};
}

}  // namespace bytewrist::loop
