// The daemon's state machine, pure: it owns every transition of DaemonState (the table of
// daemon_state.hpp, judge() included), answers the requests, and decides what the three motors are
// sent each cycle. The loop tells it what it observed and what it managed to send; it does no I/O
// and reads no clock (time comes in), so every path through it is tested without a bus or thread.
//
// One cycle: cycle(inputs) → Decision (state, what to command and send, what changed, an answer),
// then the loop acts and reports back once, with report(): what the send did. Every behaviour that
// depends on the state is decided here; the loop asks nothing of the state itself.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

#include "bytewrist/base/time.hpp"
#include "bytewrist/control/daemon_state.hpp"
#include "bytewrist/control/fault_policy.hpp"
#include "bytewrist/control/following_error.hpp"
#include "bytewrist/control/temperature_watch.hpp"
#include "bytewrist/robstride/drive_setup.hpp"

namespace bytewrist::control {

// What the three motors get this cycle.
enum class Drive : std::uint8_t {
  stop,           // reset frames (starting, ready, fault after damping, stopping after the ramp)
  stop_clearing,  // reset frames that also clear the drives' fault latches (clear_fault)
  // the robstride::DriveSetup written to each drive and read back (enabling, first): a drive
  // that restarted lost it, another tool may have changed it (Decision::setup_step says which)
  configure,
  // canTimeout read back from each drive (every kProbeEvery-th cycle of stop frames while ready
  // or at fault): a changed value says the drive restarted
  probe,
  enable,  // enable frames (enabling, until they have gone out)
  hold,    // operation control to the pose held at the enable (enabling)
  follow,  // operation control to the newest setpoint or the trajectory followed (enabled)
  damp,    // the damping command: the first moments of a fault while moving
  ramp,    // operation control braking to rest (a shutdown or a disable while moving)
};
std::string_view to_string(Drive drive);

// While ready or at fault, every this many cycles of stop frames is a probe instead.
inline constexpr int kProbeEvery = 10;
// A restarted drive whose zero is stored may be enabled again only where it stands within this
// (rad) of its last known position: a drive in reset is limp and the wrist settles a little in
// it, while a lost zero is off by an arbitrary angle (the drive's power-on reading). Further, its
// zero is checked by re-homing.
inline constexpr double kZeroTrustWindow = 0.1;
// configure's steps: robstride::kSetupWrites writes, then the read-backs, round and round until
// all confirm.
using robstride::kSetupWrites;

struct SupervisorTiming {
  std::chrono::nanoseconds enable_timeout{std::chrono::milliseconds(500)};
  // After a fault while moving: this long of damping before the stop frames.
  std::chrono::nanoseconds damping{std::chrono::milliseconds(100)};
  // After a disable has brought the motion to rest: this long of damping before the stop frames.
  std::chrono::nanoseconds disable_damping{std::chrono::milliseconds(500)};
  // Shutdown gives up waiting for the motors to confirm reset after this long.
  std::chrono::nanoseconds stop_timeout{std::chrono::seconds(2)};
  // clear_fault judges the cause this many cycles after its clearing stop frames went out.
  int clear_cycles = 3;
  // The motors' own canTimeout (0: off): a loop stall this long has stopped them.
  std::chrono::nanoseconds motor_can_timeout{0};
  // Each motor's zero survives a power cycle (motors[i].zero_stored).
  std::array<bool, 3> zero_stored{};
};

struct PendingRequest {
  Request request = Request::enable;
  std::uint64_t sequence = 0;
};

struct Answer {
  std::uint64_t sequence = 0;
  Verdict verdict = Verdict::refused;
  DaemonState state = DaemonState::starting;  // after the request
  std::optional<FaultReason> cause;           // refused because of this fault
};

// What the loop knows this cycle.
struct CycleInputs {
  MonotonicTime now{};
  const MotorObservations* motors = nullptr;  // never null
  BusHealth bus = BusHealth::ok;
  bool measured_ok = false;  // the measured positions give a valid pose
  bool shutdown = false;     // SIGTERM/SIGINT asked for it (a Request::shutdown)
  // The time since the previous cycle when the loop itself was not run for a period or more
  // (0: it ran on time): the motors heard nothing from it for that long.
  std::chrono::nanoseconds own_stall{0};
  std::optional<PendingRequest> request;
  std::optional<ForeignCommand> foreign;  // the newest one received since the last cycle
};

// An enable this soon after another controller commanded one of the motors is refused.
inline constexpr std::chrono::seconds kForeignQuiet{2};

// What the loop's send of a Decision did.
struct SendReport {
  MonotonicTime now{};
  Drive drive = Drive::stop;  // what went out: a command that failed its guard went out as stop
  int frames = 0;  // how many of its three frames the bus took (in motor order: a partial send
                   // reached the first motors)
  // The controller could not give a guarded command (nothing unguarded was sent): the motor the
  // guard named (-1: none in particular). Latches command_guard while moving; during the shutdown
  // ramp it ends the ramp.
  std::optional<int> guard_failed;
  bool at_rest = false;  // the ramp came to rest
};

struct Decision {
  DaemonState state = DaemonState::starting;
  Drive drive = Drive::stop;
  // Setpoints and trajectories move the target (enabled); otherwise trajectories are dropped.
  bool follows_requests = false;
  // The last command is the wrist's commanded pose (enabling, enabled, stopping); otherwise the
  // measured pose stands for it.
  bool shows_command = false;
  bool idle = false;              // nothing is commanded and no command is kept (starting, ready)
  bool entered_enabling = false;  // restart the command path at the measured pose
  bool start_ramp = false;  // head for the stopping pose (a shutdown's or a disable's ramp begins)
  bool fault_latched = false;       // a fault latched this cycle (dump the flight recorder)
  bool forget_fault_words = false;  // clear_fault began: the motors' type-21 words are stale
  // configure: write DriveSetup[step] (< kSetupWrites), else read back DriveSetup[step - 3]
  int setup_step = 0;
  std::optional<Answer> answer;  // for the request of this or an earlier cycle
};

class Supervisor {
 public:
  Supervisor(const FaultLimits& limits, const SupervisorTiming& timing)
      : limits_(limits), timing_(timing) {}

  // Start-up has heard every motor: starting → ready.
  void begin() noexcept;
  Decision cycle(const CycleInputs& in) noexcept;
  // What the state stands for between cycles (the decision of a cycle with nothing new).
  Decision standing() const noexcept;

  // The loop's one report after acting on a Decision. Returns true when a fault latched now.
  bool report(const SendReport& report) noexcept;

  DaemonState state() const noexcept { return state_; }
  const FaultLatch& latch() const noexcept { return latch_; }
  bool finished() const noexcept { return finished_; }
  // Shutdown ended with every motor confirmed out of run mode.
  bool stopped_cleanly() const noexcept { return stopped_cleanly_; }
  // Motor `motor` (0..2) is at or above limits.temperature_warning (TemperatureWatch).
  bool temperature_warning(int motor) const noexcept { return temperature_.warning(motor); }
  const FaultLimits& limits() const noexcept { return limits_; }

 private:
  std::optional<Answer> take(const PendingRequest& request, const CycleInputs& in,
                             Decision& out) noexcept;
  void check_own_stall(const CycleInputs& in, Decision& out) noexcept;
  void check_faults(const CycleInputs& in, Decision& out) noexcept;
  void check_temperatures(const CycleInputs& in, Decision& out) noexcept;
  std::optional<Answer> finish_clearing(const CycleInputs& in) noexcept;
  void latch(const FaultReason& reason, MonotonicTime now, Decision* out) noexcept;
  void enter_stopping(MonotonicTime now, Decision& out) noexcept;
  Drive choose_drive(const CycleInputs& in) noexcept;
  Drive stop_or_probe(const CycleInputs& in) noexcept;
  void check_restarts(const CycleInputs& in, Decision& out) noexcept;
  void note_known_positions(const CycleInputs& in) noexcept;
  std::optional<FaultReason> zero_doubt(const CycleInputs& in) const noexcept;
  bool setup_confirmed(const CycleInputs& in) const noexcept;
  Answer answer(std::uint64_t sequence, Verdict verdict,
                std::optional<FaultReason> cause = std::nullopt) const noexcept;

  FaultLimits limits_;
  SupervisorTiming timing_;
  FollowingWatch following_;
  TemperatureWatch temperature_;
  std::optional<FaultReason> last_foreign_;  // the newest foreign command seen
  DaemonState state_ = DaemonState::starting;
  FaultLatch latch_;

  MonotonicTime enable_started_{};
  int setup_step_ = 0;  // configure's next step (past the writes: the read-backs, round and round)
  // Restarts: which motors came back since start-up or their last enable; each motor's last
  // known position (while in run mode under this daemon, or at a probe its read-back confirmed),
  // and the position at the newest probe sent.
  std::array<bool, 3> restarted_{};
  bool positions_known_ = false;
  std::array<double, 3> known_position_{};
  std::array<double, 3> probed_position_{};
  std::array<std::uint32_t, 3> confirmations_seen_{};
  int probe_countdown_ = kProbeEvery;
  bool enable_sent_ = false;
  bool commanded_ = false;  // an operation-control command went out since the enable
  MonotonicTime damping_until_{};
  int clearing_cycles_ = 0;  // > 0 while a clear_fault is in progress
  std::uint64_t clearing_sequence_ = 0;
  bool ramping_ = false;
  MonotonicTime stop_deadline_{};      // the ramp's (a shutdown's: the confirmation's too)
  MonotonicTime disable_damped_at_{};  // a disable's damping ends (set once its ramp ended)
  int stop_cycles_ = 0;                // cycles of stop frames sent while stopping
  bool finished_ = false;
  bool stopped_cleanly_ = false;
};

}  // namespace bytewrist::control
