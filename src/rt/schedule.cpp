#include "bytewrist/rt/schedule.hpp"

#include <algorithm>

namespace bytewrist::rt {

DeadlineSchedule::DeadlineSchedule(std::chrono::nanoseconds period, MonotonicTime start)
    : period_(std::max(period, std::chrono::nanoseconds(1))), deadline_(start) {}

MonotonicTime DeadlineSchedule::next_deadline(MonotonicTime now) {
  deadline_ += period_;
  if (now >= deadline_) {
    // Late: jump to the first grid point still ahead of now instead of running the missed ones.
    const std::int64_t missed = (now - deadline_) / period_ + 1;
    deadline_ += missed * period_;
    ++overruns_;
    skipped_ += static_cast<std::uint64_t>(missed);
  }
  return deadline_;
}

void PeriodStats::record(std::chrono::nanoseconds period) {
  const std::int64_t clamped = std::max<std::int64_t>(period.count(), 0);
  const auto bin = static_cast<std::size_t>(clamped / kBinNs);
  ++bins_[std::min(bin, kBins)];
  ++samples_;
  sum_ns_ += static_cast<double>(clamped);
  max_ns_ = std::max(max_ns_, clamped);
}

PeriodSummary PeriodStats::summary() const {
  PeriodSummary out;
  out.samples = samples_;
  if (samples_ == 0) return out;
  out.mean_us = sum_ns_ / static_cast<double>(samples_) / 1e3;
  out.max_us = static_cast<double>(max_ns_) / 1e3;
  const std::uint64_t rank = (samples_ * 99 + 99) / 100;  // ceil(0.99·n)
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i <= kBins; ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      out.p99_us = i == kBins ? out.max_us
                              : std::min(out.max_us, static_cast<double>((i + 1) * kBinNs) / 1e3);
      break;
    }
  }
  return out;
}

void PeriodStats::reset() {
  *this = PeriodStats{};
}

}  // namespace bytewrist::rt
