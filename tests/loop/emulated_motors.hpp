// Test helper: the far end of a socketpair bus served by the emulator library. The three motors of
// a config run as emu::EmulatedMotor drives (the protocol, the physics, the reply latencies, the
// fault injections of bytewrist-emu) and advance only to the injected times the test passes in.
#pragma once

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "bytewrist/can/socketpair_bus.hpp"
#include "bytewrist/config/config.hpp"
#include "bytewrist/config/loop_settings.hpp"
#include "bytewrist/emu/emulator.hpp"
#include "bytewrist/emu/fault_injection.hpp"

namespace bytewrist::loop::testing {

inline std::vector<emu::MotorSetup> emulated_setups(const config::Config& config) {
  std::vector<emu::MotorSetup> setups(3);
  for (int i = 0; i < 3; ++i) {
    setups[i].id = static_cast<robstride::MotorId>(config.motors[i].id);
    setups[i].ranges = *robstride::find_model(config.motors[i].model);
    setups[i].host = static_cast<robstride::HostId>(config.can.host_id);
  }
  return setups;
}

class EmulatedMotors {
 public:
  // The drives as start-up leaves them: their DriveSetup written (start-up's replies dropped).
  EmulatedMotors(can::SocketPairPeer& peer, const config::Config& config, MonotonicTime now)
      : peer_(peer), emulator_(emulated_setups(config), now) {
    const auto host = static_cast<robstride::HostId>(config.can.host_id);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto id = static_cast<robstride::MotorId>(config.motors[i].id);
      for (const robstride::DriveSetting& s : config::drive_setup_of(config, i)) {
        emulator_.on_frame(*robstride::encode_write_param(host, id, s.index, s.value), now);
      }
    }
    (void)emulator_.take_due(now + std::chrono::seconds(1));
  }

  // Every frame the bus has sent so far, each handed to the drives as seen at `now`.
  std::vector<CanFrame> receive_sent(MonotonicTime now) {
    std::vector<CanFrame> sent;
    // A deadline in the past: the peer takes what is queued and never waits.
    while (auto frame = peer_.next_sent(MonotonicTime{})) {
      sent.push_back(*frame);
      emulator_.on_frame(*frame, now);
    }
    return sent;
  }

  // Advances the drives to `now` and writes the frames due by then into the bus.
  void send_due(MonotonicTime now) {
    emulator_.tick(now);
    for (const CanFrame& frame : emulator_.take_due(now)) peer_.inject(frame);
  }

  // When a frame is next due or a drive next needs a tick.
  MonotonicTime next_wake(MonotonicTime now) const { return emulator_.next_wake(now); }

  // One bytewrist-emu injection line, e.g. "silent 2" (IDs are CAN IDs), applied at `now`.
  void inject(std::string_view line, MonotonicTime now) {
    const auto injection = emu::parse_injection(line);
    ASSERT_TRUE(injection) << injection.error().message();
    inject(*injection, now);
  }
  void inject(const emu::Injection& injection, MonotonicTime now) {
    const auto applied = emulator_.inject(injection, now);
    ASSERT_TRUE(applied) << applied.error().message();
  }
  // Moves motor `index`'s shaft (a start position), exactly: no text round trip.
  void place(int index, double position, MonotonicTime now) {
    inject(
        emu::Injection{
            .kind = emu::Injection::Kind::position, .motor = motor(index).id(), .value = position},
        now);
  }

  // Motor `index` (0..2, the config's order).
  const emu::EmulatedMotor& motor(int index) const { return emulator_.motors().at(index); }

 private:
  can::SocketPairPeer& peer_;
  emu::Emulator emulator_;
};

}  // namespace bytewrist::loop::testing
