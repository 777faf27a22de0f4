// The temperature rule, pure: the daemon's own thresholds below the drives' (a wrist in a cabinet
// or a glove box is stopped while its drives are still well inside their range). A motor whose
// reported winding temperature is at or above the fault threshold on kHotReplies of its replies in
// a row is overheated; one at or above the warning threshold is flagged until it falls
// kTemperatureHysteresis below it. A reading counts only from a new status frame (type 2 or 24):
// the firmware-version answer that shares type 2 is told apart by the decoder and never sets it.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "bytewrist/base/time.hpp"
#include "bytewrist/control/fault_policy.hpp"

namespace bytewrist::control {

// A winding heats and cools over seconds and a drive reports it to the tenth of a degree: a
// threshold crossed on this many replies in a row (6 ms at 500 Hz) is a hot motor, one crossed on
// a single reply is a corrupted or misread frame, which is no reason to stop a moving wrist.
inline constexpr int kHotReplies = 3;
// A flagged motor is flagged again only once it cooled this far below the warning threshold
// (°C): a temperature hovering at the threshold is not a warning line every few replies.
inline constexpr double kTemperatureHysteresis = 5.0;

struct TemperatureLimits {  // °C; infinite: none
  double warning = std::numeric_limits<double>::infinity();
  double fault = std::numeric_limits<double>::infinity();
};

// motor_overheated's bits: the motor's temperature in tenths of a degree in the low 16 bits, the
// threshold it reached in the high 16 (both as the drives report them, 0 to 6553.5 °C).
std::uint32_t overheat_bits(double temperature, double threshold) noexcept;
double overheat_temperature(std::uint32_t bits) noexcept;
double overheat_threshold(std::uint32_t bits) noexcept;

// The first motor, in stage order, whose newest reading is at or above the fault threshold
// (motor_overheated): an enable and a clear_fault are refused while one is.
std::optional<FaultReason> check_hot(const MotorObservations& motors, double fault,
                                     MonotonicTime now) noexcept;

class TemperatureWatch {
 public:
  // One cycle: takes each motor's newest reply if it is new, counting the replies in a row at or
  // above the fault threshold, and updates its warning flag.
  void observe(const MotorObservations& motors, const TemperatureLimits& limits) noexcept;
  // The first motor, in stage order, at or above the fault threshold on kHotReplies replies in a
  // row: motor_overheated with its newest temperature.
  std::optional<FaultReason> overheated(const MotorObservations& motors,
                                        const TemperatureLimits& limits,
                                        MonotonicTime now) const noexcept;
  // At or above the warning threshold, until it fell kTemperatureHysteresis below it.
  bool warning(int motor) const noexcept { return warning_[motor]; }

 private:
  std::array<MonotonicTime, 3> last_reply_{};
  std::array<int, 3> hot_replies_{};
  std::array<bool, 3> warning_{};
};

}  // namespace bytewrist::control
