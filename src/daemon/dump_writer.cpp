#include "bytewrist/daemon/dump_writer.hpp"

#include <malloc.h>

#include <utility>

#include "thread_stacks.hpp"

namespace bytewrist::daemon {

DumpWriter::DumpWriter(const FaultArchive& archive, Report report, std::size_t stack_bytes)
    : archive_(archive), report_(std::move(report)) {
  thread_.emplace(stack_bytes, "bw-dumps", [this] { run(); });
}

DumpWriter::~DumpWriter() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  wake_.notify_one();
  thread_.reset();
}

void DumpWriter::post(std::string path, std::vector<loop::StatusRecord> samples) {
  {
    std::lock_guard lock(mutex_);
    if (waiting_.size() < kMaxWaiting) {
      waiting_.push_back({std::move(path), std::move(samples)});
      wake_.notify_one();
      return;
    }
  }
  report_({std::move(path), std::nullopt, true, {}});
}

std::string DumpWriter::last_written() const {
  std::lock_guard lock(mutex_);
  return last_written_;
}

void DumpWriter::run() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return done_ || !waiting_.empty(); });
      if (waiting_.empty()) return;  // done, and nothing left to write
      job = std::move(waiting_.front());
      waiting_.pop_front();
    }
    Outcome outcome{job.path, std::nullopt, false, {}};
    if (auto written = loop::write_dump_file(job.path, job.samples); !written) {
      outcome.error = written.error();
    }
    job.samples = {};
    // The copy of the ring (megabytes) would stay in the locked heap: give it back, but for the
    // heap kept for requests.
    malloc_trim(kRequestHeap);
    if (!outcome.error) {
      outcome.removed = archive_.prune();
      std::lock_guard lock(mutex_);
      last_written_ = job.path;
    }
    report_(outcome);
  }
}

}  // namespace bytewrist::daemon
