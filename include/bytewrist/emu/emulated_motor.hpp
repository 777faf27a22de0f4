// One emulated RobStride drive: the protocol responder of docs/robstride-protocol.md §10 over the
// MotorPhysics model, in operation control or the run modes of drive_modes.hpp, with fault
// injection. Pure: frames and the monotonic time come in as
// arguments and the frames to send go out with the time they are due, so the whole behaviour is
// testable frame by frame, no bus.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <vector>

#include "bytewrist/base/can_frame.hpp"
#include "bytewrist/base/time.hpp"
#include "bytewrist/emu/drive_modes.hpp"
#include "bytewrist/emu/fault_injection.hpp"
#include "bytewrist/emu/motor_physics.hpp"
#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/models.hpp"

namespace bytewrist::emu {

using std::chrono::nanoseconds;

struct Outgoing {
  MonotonicTime due;
  CanFrame frame;
};

// Reply latencies of a real drive (docs/robstride-protocol.md §10, bench p50 values).
struct ReplyTiming {
  nanoseconds status{200'000};     // type 2 after types 1, 4, 6, 18, 22, 24
  nanoseconds enable{1'500'000};   // the Run status after an enable
  nanoseconds device_id{150'000};  // type 0
  nanoseconds read_param{200'000};
  nanoseconds blackout_delay{550'000'000};  // after a set-zero, silence starts this much later
  nanoseconds blackout_length{55'000'000};  // ... and lasts this long
};

// What a drive keeps across a power cycle: what its last save (type 22) stored, or what it left
// the factory with.
struct DriveFlash {
  robstride::MotorId id = 1;
  double zero_offset = 0;  // the zero's shaft angle from the encoder's origin (rad)
  std::map<std::uint16_t, robstride::ParamValue> params;  // the whole table
  friend bool operator==(const DriveFlash&, const DriveFlash&) = default;
};

struct MotorSetup {
  robstride::MotorId id = 1;
  int slot = 0;  // its place on the bus (the config's order): part of its UID
  // A flash kept from an earlier run (the emulator's state file): its ID, zero and parameters
  // replace the factory's; the shaft stands at `shaft_angle` from the encoder's origin.
  std::optional<DriveFlash> flash;
  double shaft_angle = 0;
  // Its zero survives a power cycle (the config's motors[i].zero_stored): it keeps what its flash
  // holds (a saved zero, else the factory's). Without, it comes back with its zero where its shaft
  // stands (it reads 0 there): the zero moved by the position it had.
  bool keeps_zero = true;
  robstride::ModelRanges ranges;
  // The drive's own velocity range as a multiple of the model's, for both directions of its
  // frames: a drive built with other ranges (e.g. 0.66 for an RS05 using the Python SDK's ±33 rad/s
  // where the manual says ±50), which the commissioning check must catch.
  double velocity_scale = 1.0;
  robstride::HostId host = robstride::kDefaultHostId;
  PhysicsParams physics;
  ReplyTiming timing;
  std::uint64_t seed = 1;
};

class EmulatedMotor {
 public:
  EmulatedMotor(const MotorSetup& setup, MonotonicTime now);

  // A frame seen on the bus at `now`; replies (if any) are appended to `out`.
  void on_frame(const CanFrame& frame, MonotonicTime now, std::vector<Outgoing>& out);
  // Advances the physics to `now` and emits what time alone causes: active reports, the canTimeout
  // drop to reset, over-temperature.
  void tick(MonotonicTime now, std::vector<Outgoing>& out);
  // When tick() next has something to do (a report, the canTimeout expiry; at the latest in 20 ms).
  MonotonicTime next_event(MonotonicTime now) const;

  // Applies one injection at `now`; a raised fault is reported at once (type 21, status bits).
  void inject(const Injection& injection, MonotonicTime now, std::vector<Outgoing>& out);

  robstride::MotorId id() const { return id_; }
  robstride::MotorMode mode() const { return mode_; }
  std::uint8_t faults() const { return faults_; }
  const MotorState& state() const { return physics_.state(); }
  bool active_report() const { return active_report_; }
  std::optional<RunMode> run_mode() const;  // none for a value no mode has
  const ModeDrive& drive() const { return drive_; }
  robstride::DeviceUid uid() const { return uid_; }
  // What a power cycle would keep, and how many saves changed it so far.
  const DriveFlash& flash() const { return flash_; }
  unsigned saves() const { return saves_; }
  // The shaft's angle from the encoder's origin (the reported position is from the zero).
  double shaft_angle() const { return state().position + zero_offset_; }
  // Off and on again: the flash's ID, zero (or none, MotorSetup::keeps_zero) and parameters, reset
  // mode, no faults, no reports.
  void power_cycle(MonotonicTime now);

  // The stepping of a loaded emulator, which moves its three motors together (emulator.hpp): the
  // whole steps from the physics' time to `now`; the torque the drive applies in the next step, at
  // the present state (its law advances: run modes keep state); that step taken with the velocity
  // the coupled motion found, or uncoupled, on this motor's inertia alone.
  long steps_to(MonotonicTime now) const;
  double drive_torque();
  void take_step(double torque, double velocity);
  void take_uncoupled_step(double torque);
  const PhysicsParams& physics_params() const { return physics_.params(); }

 private:
  void advance_to(MonotonicTime now);
  void on_mit_frame(const CanFrame& frame, MonotonicTime now, std::vector<Outgoing>& out);
  nanoseconds step_length() const;
  void reply(robstride::Message message, MonotonicTime due, std::vector<Outgoing>& out);
  robstride::Feedback status(bool active_report) const;
  void latch_fault(std::uint8_t status_bits, std::uint32_t fault_word, MonotonicTime now,
                   std::vector<Outgoing>& out);
  void handle(const robstride::Message& message, MonotonicTime now, std::vector<Outgoing>& out);
  std::optional<robstride::ParamBytes> read_param(std::uint16_t index) const;
  void write_param(std::uint16_t index, const robstride::ParamValue& value);
  void start_run_mode();
  ModeParams mode_params() const;
  float param_float(std::uint16_t index) const;
  nanoseconds report_period() const;
  bool in_blackout(MonotonicTime now) const;

  robstride::MotorId id_;
  double zero_offset_ = 0;  // rad, as DriveFlash::zero_offset, unsaved changes included
  bool keeps_zero_ = true;
  DriveFlash flash_;
  unsigned saves_ = 0;
  robstride::ModelRanges ranges_;
  robstride::HostId host_;
  ReplyTiming timing_;
  robstride::DeviceUid uid_{};
  MotorPhysics physics_;
  MonotonicTime physics_time_;

  robstride::MotorMode mode_ = robstride::MotorMode::reset;
  std::uint8_t faults_ = 0;  // latched status fault bits
  robstride::OperationCommand command_;
  ModeDrive drive_;  // run modes 1, 2, 3, 5
  std::map<std::uint16_t, robstride::ParamValue> params_;
  bool active_report_ = false;
  MonotonicTime next_report_;
  MonotonicTime last_frame_;

  // Injections.
  bool silent_ = false;
  bool mit_protocol_ = false;
  bool blackout_after_zero_ = false;
  nanoseconds late_{0};
  nanoseconds jitter_{0};
  double drop_fraction_ = 0;
  bool under_voltage_ = false;
  std::optional<MonotonicTime> blackout_start_;
  std::mt19937_64 random_;
};

}  // namespace bytewrist::emu
