// The fault policy, pure: from what the loop knows of the three motors and the bus, decide whether
// a fault latches and why. Any one motor's fault stops all three (a parallel mechanism with one
// limp motor can back-drive the others). The latched reason stays until clear() succeeds, which it
// does only once the cause is gone.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "bytewrist/base/time.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/turn_tracker.hpp"

namespace bytewrist::control {

enum class FaultKind : std::uint8_t {
  motor_fault_bits,         // a status (type 2/24) or type-21 frame reports fault bits
  motor_silent,             // no feedback for longer than timeouts.feedback
  replies_missing,          // too many commands in a row or in the recent window went unanswered
  left_run_mode,            // a motor dropped out of run mode while enabled
  enable_failed,            // a motor did not reach run mode after enable
  kinematic_inconsistency,  // the measured motor positions give no valid pose (FK fails / outside)
  command_guard,            // a computed command failed the last check before encoding
  bus_off,                  // the CAN controller went bus-off
  interface_lost,           // the CAN interface went down or vanished
  loop_stalled,  // the loop itself was not run for longer than the motors' canTimeout (bits: ms)
  position_ambiguous,  // a motor's turn count across its position field's wraps is lost (bits:
                       // the robstride::PositionDoubt); only a restart re-establishes it
  following_error,     // a motor stayed out of its command's window too long (bits: error, mrad)
  foreign_commander,   // a command frame to one of the motors that this daemon did not send (bits:
                       // its CAN ID)
  motor_restarted,     // a motor came back from a reset or power cycle (bits: RestartSign)
  motor_overheated,    // a motor at or above limits.temperature_fault while the wrist may move
                       // (bits: its temperature and the threshold, overheat_bits())
};
std::string_view to_string(FaultKind kind);

// motor_restarted's bits: the sign in the low byte; a zero that moved also gives by how much
// (mrad, from bit 8). Seen: its canTimeout read back as another value than the one written (a
// drive's RAM is lost with its power). The other two refuse an enable after it.
enum class RestartSign : std::uint8_t {
  watchdog_lost = 0,    // its canTimeout read back changed: its settings were lost
  zero_not_stored = 1,  // an enable after it: the config says its zero is not stored
  zero_moved = 2,       // an enable after it: its position left the last known one
};
inline constexpr std::uint32_t restart_bits(RestartSign sign, std::uint32_t mrad = 0) noexcept {
  return static_cast<std::uint32_t>(sign) | (mrad << 8);
}

struct FaultReason {
  FaultKind kind = FaultKind::motor_fault_bits;
  int motor = -1;          // 0..2 when one motor is at fault, else -1
  std::uint32_t bits = 0;  // the fault bits (status bits, or the type-21 fault word)
  MonotonicTime at{};      // when it was found
  // The bits are a type-21 fault word rather than status-frame bits: the two number their faults
  // differently (status bit 0 is under-voltage, fault-word bit 0 over-temperature).
  bool from_fault_word = false;

  // e.g. "motor 2 (id 2): fault bits over_temperature"; built off the real-time path.
  std::string describe(const std::array<int, 3>& motor_ids) const;
};

// What the loop knows of one motor, updated from its replies.
struct MotorObservation {
  bool seen = false;
  MonotonicTime last_feedback{};  // when the newest status frame came
  robstride::MotorMode mode = robstride::MotorMode::reset;
  std::uint8_t status_faults = 0;  // Feedback::faults of the newest status
  std::uint32_t fault_word = 0;    // newest type-21 fault word (0 once a status shows no fault)
  double position = 0, velocity = 0, torque = 0, temperature = 0;  // position: multi-turn
  // Why its turn count is lost (none: position is known); it stays lost.
  robstride::PositionDoubt position_doubt = robstride::PositionDoubt::none;
  std::uint32_t misses_in_a_row = 0;  // commands whose reply did not arrive before the next one
  std::uint64_t recent_misses = 0;    // bit i = the i-th most recent command went unanswered
  std::uint64_t total_misses = 0;
  // The position of the last operation command with a position gain that went out to it; false
  // while it gets none (stop, damping): nothing to follow.
  bool commanded = false;
  double command = 0;
  // Read-backs (type 17) of its robstride::DriveSetup: bit k is set in `confirmed` when setting k
  // was read back with its value since it was last written, in `contradicted` when it was read
  // back with another; `watchdog_confirmations` counts the read-backs that showed its canTimeout.
  std::uint8_t setup_confirmed = 0;
  std::uint8_t setup_contradicted = 0;
  std::uint32_t watchdog_confirmations = 0;
};
using MotorObservations = std::array<MotorObservation, 3>;

enum class BusHealth : std::uint8_t { ok, bus_off, interface_lost };

// A command frame to one of the wrist's motors that this daemon did not send (its own frames are
// not looped back to it): another controller on the bus.
struct ForeignCommand {
  int motor = 0;             // 0..2
  std::uint32_t can_id = 0;  // the frame's identifier
};

// A motor whose newest miss streak is at most this long still counts as answering (window rule).
inline constexpr std::uint32_t kStillAnsweringMisses = 8;

struct FaultLimits {
  std::chrono::nanoseconds feedback_timeout{0};
  std::uint32_t max_misses_in_a_row = 0;
  std::uint32_t max_recent_misses = 0;  // of the last 64 commands
  // A motor out of this window (rad) around its command for longer than this time is not
  // following: limits.following_window and limits.following_time.
  double following_window = 0.0;
  std::chrono::nanoseconds following_time{0};
  // limits.temperature_warning and limits.temperature_fault (°C); infinite: none.
  double temperature_warning = std::numeric_limits<double>::infinity();
  double temperature_fault = std::numeric_limits<double>::infinity();
};

// Records whether the command just before this cycle was answered.
void record_reply(MotorObservation& motor, bool answered) noexcept;

// The checks that apply in every state in which the motors are polled: the bus, fault bits, a
// lost turn count, silence, then reply misses (too many in a row, or too many of the last 64 while
// the motor still answers now and then). Returns the first fault found, motors in stage order.
std::optional<FaultReason> check_motors(const MotorObservations& motors, BusHealth bus,
                                        const FaultLimits& limits, MonotonicTime now) noexcept;

// A motor whose canTimeout was read back with another value than the one written came back from
// a reset or power cycle (a drive keeps it in RAM only); the first such motor, in stage order,
// that is not `known` to have restarted already.
std::optional<FaultReason> check_restarted(const MotorObservations& motors,
                                           const std::array<bool, 3>& known,
                                           MonotonicTime now) noexcept;

// Enabled only: every motor must be in run mode.
std::optional<FaultReason> check_run_mode(const MotorObservations& motors,
                                          MonotonicTime now) noexcept;

// The latch. latch() keeps the first reason until clear().
class FaultLatch {
 public:
  // Latches `reason` unless a fault is already latched; returns true when it latched now.
  bool latch(const FaultReason& reason) noexcept;
  // Clears the latch when the current checks (`still`) find nothing; returns whether it cleared.
  bool clear(const std::optional<FaultReason>& still) noexcept;
  // A restart explains whatever latched before it (the silence or reset it caused): it replaces
  // any other reason. Returns true when the reason changed.
  bool restarted(const FaultReason& reason) noexcept;
  const std::optional<FaultReason>& reason() const noexcept { return reason_; }
  bool latched() const noexcept { return reason_.has_value(); }

 private:
  std::optional<FaultReason> reason_;
};

}  // namespace bytewrist::control
