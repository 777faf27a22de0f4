#include "bytewrist/robstride/turn_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "bytewrist/robstride/position_field.hpp"

namespace bytewrist::robstride {

std::string_view to_string(PositionDoubt doubt) {
  switch (doubt) {
    case PositionDoubt::none:
      return "none";
    case PositionDoubt::reports_interrupted:
      return "reports_interrupted";
    case PositionDoubt::implausible_jump:
      return "implausible_jump";
  }
  return "unknown";
}

TurnTracker::TurnTracker(const ModelRanges& ranges, std::chrono::nanoseconds report_age) noexcept
    : period_(position_field_period(ranges)),
      max_speed_(ranges.velocity),
      report_age_(report_age) {}

void TurnTracker::start(double reported, MonotonicTime at) noexcept {
  started_ = true;
  doubt_ = PositionDoubt::none;
  last_reported_ = reported;
  last_at_ = at;
  turns_ = 0;
}

void TurnTracker::set_travel(double low, double high) noexcept {
  travel_low_ = low;
  travel_high_ = high;
  travel_fits_ = high - low < period_;
}

Expected<double, PositionDoubt> TurnTracker::update(double reported, MonotonicTime at) noexcept {
  if (!started_) start(reported, at);
  if (travel_fits_) {
    // The one position of the travel the report can name (the one nearest its middle).
    const double middle = 0.5 * (travel_low_ + travel_high_);
    const long turns = std::lround((middle - reported) / period_);
    const double position = reported + static_cast<double>(turns) * period_;
    if (position >= travel_low_ && position <= travel_high_) {
      doubt_ = PositionDoubt::none;
      turns_ = turns;
      last_reported_ = reported;
      last_at_ = at;
      return position;
    }
    // Outside the travel (pushed there): followed by continuity below.
  }
  if (doubt_ != PositionDoubt::none) return unexpected(doubt_);
  const auto interval = std::max(at - last_at_, MonotonicClock::duration::zero()) + report_age_;
  const double reach = max_speed_ * std::chrono::duration<double>(interval).count();
  double step = reported - last_reported_;
  long turns = turns_;
  if (step > period_ / 2) {
    step -= period_;
    --turns;
  } else if (step < -period_ / 2) {
    step += period_;
    ++turns;
  }
  if (reach >= period_ / 2) {
    doubt_ = PositionDoubt::reports_interrupted;
  } else if (std::abs(step) > reach) {
    doubt_ = PositionDoubt::implausible_jump;
  }
  if (doubt_ != PositionDoubt::none) return unexpected(doubt_);
  turns_ = turns;
  last_reported_ = reported;
  last_at_ = at;
  return reported + static_cast<double>(turns_) * period_;
}

}  // namespace bytewrist::robstride
