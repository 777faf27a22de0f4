#include "bytewrist/control/fault_policy.hpp"

#include <bit>
#include <cstdio>

#include "bytewrist/control/temperature_watch.hpp"
#include "bytewrist/robstride/drive_setup.hpp"
#include "bytewrist/robstride/faults.hpp"

namespace bytewrist::control {

namespace {

std::string restart_text(std::uint32_t bits) {
  constexpr std::string_view kWhatToDo =
      ": re-home it with the commissioning verbs (docs/commissioning.md) and restart the daemon";
  switch (static_cast<RestartSign>(bits & 0xFF)) {
    case RestartSign::watchdog_lost:
      return ": it came back from a power cycle or reset (its canTimeout read back changed, its "
             "settings were lost); clear_fault, and enable writes them again";
    case RestartSign::zero_not_stored:
      return std::string(
                 ": it came back from a power cycle or reset and its zero is not stored "
                 "(zero_stored is false in its config), so its position cannot be trusted") +
             std::string(kWhatToDo);
    case RestartSign::zero_moved: {
      char moved[32];
      std::snprintf(moved, sizeof moved, "%.3f", (bits >> 8) / 1000.0);
      return std::string(": it came back from a power cycle or reset ") + moved +
             " rad away from its last known position, so its zero may have moved" +
             std::string(kWhatToDo);
    }
  }
  return "";
}

}  // namespace

std::string_view to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::motor_fault_bits:
      return "motor_fault_bits";
    case FaultKind::motor_silent:
      return "motor_silent";
    case FaultKind::replies_missing:
      return "replies_missing";
    case FaultKind::left_run_mode:
      return "left_run_mode";
    case FaultKind::enable_failed:
      return "enable_failed";
    case FaultKind::kinematic_inconsistency:
      return "kinematic_inconsistency";
    case FaultKind::command_guard:
      return "command_guard";
    case FaultKind::bus_off:
      return "bus_off";
    case FaultKind::interface_lost:
      return "interface_lost";
    case FaultKind::loop_stalled:
      return "loop_stalled";
    case FaultKind::position_ambiguous:
      return "position_ambiguous";
    case FaultKind::following_error:
      return "following_error";
    case FaultKind::foreign_commander:
      return "foreign_commander";
    case FaultKind::motor_restarted:
      return "motor_restarted";
    case FaultKind::motor_overheated:
      return "motor_overheated";
  }
  return "unknown";
}

std::string FaultReason::describe(const std::array<int, 3>& motor_ids) const {
  std::string out(to_string(kind));
  if (motor >= 0 && motor < 3) {
    out +=
        ": motor " + std::to_string(motor + 1) + " (id " + std::to_string(motor_ids[motor]) + ")";
  }
  if (kind == FaultKind::motor_fault_bits && bits != 0) {
    const bool status = !from_fault_word;
    out += status ? " status faults " : " fault word ";
    out += robstride::bit_names(
        status ? robstride::status_fault_names() : robstride::fault_word_names(), bits);
  }
  if (kind == FaultKind::loop_stalled) {
    out += ": the control loop was not run for " + std::to_string(bits) +
           " ms (a stall of this process or the host, not of the motors), longer than the "
           "motors' canTimeout: they dropped to reset by themselves";
  }
  if (kind == FaultKind::following_error) {
    char error[32];
    std::snprintf(error, sizeof error, "%.3f", bits / 1000.0);
    out += std::string(": ") + error +
           " rad from its command for longer than limits.following_time (a jammed linkage, a "
           "drive in another mode or protocol, or another program commanding it)";
  }
  if (kind == FaultKind::foreign_commander) {
    char frame[64];
    std::snprintf(frame, sizeof frame, ": frame 0x%08X (type %u) ", static_cast<unsigned>(bits),
                  static_cast<unsigned>((bits >> 24) & 0x1F));
    out += std::string(frame) +
           "came from another controller on the bus: make sure nothing else commands this "
           "wrist's motors (another daemon, a bus verb with --force, the maker's tool)";
  }
  if (kind == FaultKind::motor_restarted) out += restart_text(bits);
  if (kind == FaultKind::motor_overheated) {
    char heat[96];
    std::snprintf(heat, sizeof heat, " at %.1f °C, at or above limits.temperature_fault %g °C",
                  overheat_temperature(bits), overheat_threshold(bits));
    out += std::string(heat) +
           ": let it cool below it (less load or duty, more airflow), then clear_fault";
  }
  if (kind == FaultKind::enable_failed && bits > 0 && bits <= 3) {
    const auto setting = robstride::drive_setup(0, 0.0f)[bits - 1];
    const auto info = robstride::find_param(setting.index);
    out += std::string(": it did not confirm the ") +
           std::string(info ? info->name : std::string_view("parameter")) +
           " written at the enable (its read-back did not show the value within "
           "timeouts.startup)";
  }
  if (kind == FaultKind::position_ambiguous) {
    out += bits == static_cast<std::uint32_t>(robstride::PositionDoubt::reports_interrupted)
               ? ": its position reports stopped long enough for it to turn more than half the "
                 "position field (which covers ±4π and wraps) at its top speed"
               : ": its reported position jumped further than it can move between two reports, "
                 "which is no wrap of the position field";
    out += ": its turn count is lost; restart the daemon with every motor inside ±4π";
  }
  return out;
}

void record_reply(MotorObservation& motor, bool answered) noexcept {
  motor.recent_misses = (motor.recent_misses << 1) | (answered ? 0u : 1u);
  if (answered) {
    motor.misses_in_a_row = 0;
  } else {
    ++motor.misses_in_a_row;
    ++motor.total_misses;
  }
}

std::optional<FaultReason> check_motors(const MotorObservations& motors, BusHealth bus,
                                        const FaultLimits& limits, MonotonicTime now) noexcept {
  if (bus == BusHealth::interface_lost) return FaultReason{FaultKind::interface_lost, -1, 0, now};
  if (bus == BusHealth::bus_off) return FaultReason{FaultKind::bus_off, -1, 0, now};
  for (int i = 0; i < 3; ++i) {
    const MotorObservation& m = motors[i];
    if (m.status_faults != 0)
      return FaultReason{FaultKind::motor_fault_bits, i, m.status_faults, now};
    if (m.fault_word != 0)
      return FaultReason{FaultKind::motor_fault_bits, i, m.fault_word, now, true};
  }
  for (int i = 0; i < 3; ++i) {
    if (motors[i].position_doubt != robstride::PositionDoubt::none) {
      return FaultReason{FaultKind::position_ambiguous, i,
                         static_cast<std::uint32_t>(motors[i].position_doubt), now};
    }
  }
  for (int i = 0; i < 3; ++i) {
    const MotorObservation& m = motors[i];
    if (!m.seen || now - m.last_feedback > limits.feedback_timeout) {
      return FaultReason{FaultKind::motor_silent, i, 0, now};
    }
  }
  for (int i = 0; i < 3; ++i) {
    const MotorObservation& m = motors[i];
    // The window rule is for a motor that still answers now and then (drops, late replies); one
    // that has stopped answering altogether is the silence rule's (and the in-a-row rule's) case.
    const bool lossy =
        m.misses_in_a_row <= kStillAnsweringMisses &&
        static_cast<std::uint32_t>(std::popcount(m.recent_misses)) > limits.max_recent_misses;
    if (m.misses_in_a_row > limits.max_misses_in_a_row || lossy) {
      return FaultReason{FaultKind::replies_missing, i, 0, now};
    }
  }
  return std::nullopt;
}

std::optional<FaultReason> check_run_mode(const MotorObservations& motors,
                                          MonotonicTime now) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (motors[i].mode != robstride::MotorMode::run) {
      return FaultReason{FaultKind::left_run_mode, i, 0, now};
    }
  }
  return std::nullopt;
}

std::optional<FaultReason> check_restarted(const MotorObservations& motors,
                                           const std::array<bool, 3>& known,
                                           MonotonicTime now) noexcept {
  constexpr auto watchdog = std::uint8_t{1} << robstride::kCanTimeoutSetting;
  for (int i = 0; i < 3; ++i) {
    if (!known[i] && (motors[i].setup_contradicted & watchdog)) {
      return FaultReason{FaultKind::motor_restarted, i, restart_bits(RestartSign::watchdog_lost),
                         now};
    }
  }
  return std::nullopt;
}

bool FaultLatch::restarted(const FaultReason& reason) noexcept {
  if (reason_ && reason_->kind == FaultKind::motor_restarted) return false;
  reason_ = reason;
  return true;
}

bool FaultLatch::latch(const FaultReason& reason) noexcept {
  if (reason_) return false;
  reason_ = reason;
  return true;
}

bool FaultLatch::clear(const std::optional<FaultReason>& still) noexcept {
  if (still) return false;
  reason_.reset();
  return true;
}

}  // namespace bytewrist::control
