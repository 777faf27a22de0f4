// Follows one motor's multi-turn position through the wraps of its reported position field
// (position_field.hpp), by continuity: between two consecutive reports the motor moved by the
// smallest step that explains them, so a jump of more than half the field's period is a wrap.
// That holds only while the motor cannot have turned half a period between them: the model's
// velocity range (the fastest a drive reports) times the interval says how far it could have
// moved. A longer interruption, or a step beyond that reach, loses the turn count for good (a
// restart re-establishes it). Pure: reports and their times come in as arguments.
#pragma once

#include <chrono>
#include <cstdint>
#include <string_view>

#include "bytewrist/base/expected.hpp"
#include "bytewrist/base/time.hpp"
#include "bytewrist/robstride/models.hpp"

namespace bytewrist::robstride {

enum class PositionDoubt : std::uint8_t {
  none,                 // the turn count is known
  reports_interrupted,  // no report for so long that the motor could have turned half a period
  implausible_jump,     // two reports further apart (wrap or not) than the motor can move between
};
std::string_view to_string(PositionDoubt doubt);

class TurnTracker {
 public:
  TurnTracker() = default;
  // `report_age`: how much older than the time it is handed in a report can be; it is added to
  // every interval (a late reply read together with a fresh one must not look like a jump).
  TurnTracker(const ModelRanges& ranges, std::chrono::nanoseconds report_age) noexcept;

  // Takes `reported` as the motor's position at `at`, with no turn to add: the start-up
  // assumption (a motor beyond the field's ±P cannot be told from its wrapped report).
  void start(double reported, MonotonicTime at) noexcept;
  // The multi-turn position of a report at `at` (the first one starts the tracker), or why the
  // turn count is lost; once lost it stays lost, every later report gives the same doubt.
  Expected<double, PositionDoubt> update(double reported, MonotonicTime at) noexcept;

  // The multi-turn positions the motor can be at (its travel on this wrist). Where they fit in one
  // period of the field, a report names one of them only: the turn count is never in doubt, however
  // long the reports were interrupted.
  void set_travel(double low, double high) noexcept;

  PositionDoubt doubt() const noexcept { return doubt_; }
  // Whole periods added to the reported position (0 until the first wrap).
  long turns() const noexcept { return turns_; }

 private:
  double period_ = 0;
  double max_speed_ = 0;  // rad/s
  std::chrono::nanoseconds report_age_{0};
  bool started_ = false;
  PositionDoubt doubt_ = PositionDoubt::none;
  double last_reported_ = 0;
  MonotonicTime last_at_{};
  long turns_ = 0;
  bool travel_fits_ = false;
  double travel_low_ = 0, travel_high_ = 0;
};

}  // namespace bytewrist::robstride
