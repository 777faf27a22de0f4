// Writes flight-recorder dumps on a thread of its own, so that a large dump never delays the
// thread that feeds the service watchdog, then keeps the archive to its size. At most two dumps
// wait; one more is dropped (and said so) rather than holding memory without bound.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/daemon/fault_archive.hpp"
#include "bytewrist/daemon/thread_stack.hpp"
#include "bytewrist/loop/dump_file.hpp"
#include "bytewrist/loop/status_record.hpp"

namespace bytewrist::daemon {

class DumpWriter {
 public:
  struct Outcome {
    std::string path;
    std::optional<loop::DumpError> error;  // not written, and why
    bool dropped = false;                  // not written: too many were waiting
    std::vector<std::string> removed;      // older dumps pruned after it
  };
  // Called after each dump (on the writer's thread) and for each one dropped (on the caller's).
  using Report = std::function<void(const Outcome&)>;

  DumpWriter(const FaultArchive& archive, Report report, std::size_t stack_bytes);
  ~DumpWriter();  // writes what waits, then joins

  void post(std::string path, std::vector<loop::StatusRecord> samples);
  // The newest dump written (empty: none yet).
  std::string last_written() const;

 private:
  struct Job {
    std::string path;
    std::vector<loop::StatusRecord> samples;
  };
  void run();

  static constexpr std::size_t kMaxWaiting = 2;

  const FaultArchive& archive_;
  Report report_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> waiting_;
  std::string last_written_;
  bool done_ = false;
  std::optional<SizedThread> thread_;  // last: it uses the members above
};

}  // namespace bytewrist::daemon
