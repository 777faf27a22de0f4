// Fault-injection commands of the emulator, one per line, the same from the command line
// (--inject LINE) and at run time (lines written to the --control FIFO):
//   silent ID [on|off]          the motor answers nothing and sends no reports (unplugged)
//   late ID DURATION            every reply DURATION later (e.g. 5ms, 300us, 0.1s)
//   jitter ID DURATION          every reply up to DURATION later, uniformly at random
//   drop ID FRACTION            drops that fraction (0..1) of replies at random
//   fault ID KIND               raises a fault: over_temperature, over_current, under_voltage,
//                               encoder
//   reset ID                    leaves run mode for reset on its own, no fault (a brown-out,
//                               another host's stop frame); an enable brings it back
//   jam ID [on|off]             the shaft is held where it is (a jammed linkage): the drive
//                               still applies its torque and heats, nothing moves
//   position ID RAD             moves the shaft to RAD (e.g. a start position; beyond ±4π its
//                               reports wrap, the shaft does not)
//   temperature ID CELSIUS      sets the winding temperature
//   protocol ID private|mit     the protocol the motor speaks (mit: ignores private frames)
//   blackout-after-zero on|off  the ~50 ms silence ~0.55 s after a set-zero
//                               (docs/robstride-protocol.md §10)
//   power_cycle ID              off and on: back in reset; unsaved parameters (canTimeout) and ID
//                               are lost; the zero is the saved one where the config says
//                               zero_stored, else it moves to where the shaft stands
//   clear ID                    removes every injection of the motor (not latched faults)
// ID is a motor CAN ID (every drive at that ID), `all`, or `#N`: the Nth drive of the config
// (from 1), whatever its ID now. Pure parsing, no I/O.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "bytewrist/base/expected.hpp"

namespace bytewrist::emu {

enum class InjectedFault : std::uint8_t { over_temperature, over_current, under_voltage, encoder };

struct Injection {
  enum class Kind : std::uint8_t {
    silent,
    late,
    jitter,
    drop,
    fault,
    reset,
    jam,
    position,
    temperature,
    protocol_mit,
    blackout_after_zero,
    power_cycle,
    clear,
  };
  Kind kind = Kind::clear;
  int motor = -1;  // -1 = all motors
  int slot = -1;   // >= 0: only the drive at this place (0 = the config's first), `#N`
  bool on = true;  // silent, jam, protocol_mit (false = private), blackout_after_zero
  std::chrono::nanoseconds duration{0};  // late, jitter
  double value = 0;                      // drop fraction, position, temperature
  InjectedFault fault = InjectedFault::over_temperature;
};

enum class InjectionErrc : std::uint8_t {
  kEmpty,         // a blank line
  kUnknownVerb,   // no injection of that name
  kBadMotor,      // the motor ID is missing, or neither 0..127 nor `all`
  kBadArguments,  // the verb's arguments are missing, extra or malformed
  kUnknownFault,  // `fault ID KIND` with a KIND the emulator does not raise
  kNoSuchMotor,   // a well-formed injection for a motor the emulator does not run
};

struct InjectionError {
  InjectionErrc code = InjectionErrc::kEmpty;
  std::string verb{};  // the line's first word
  std::string arg{};   // kUnknownFault: the fault asked for
  int motor = -1;      // kNoSuchMotor: its ID

  // e.g. "usage: drop ID FRACTION (0..1)", "no emulated motor 9"
  std::string message() const;
};

// Parses one line; the error says what is wrong with it.
Expected<Injection, InjectionError> parse_injection(std::string_view line);

}  // namespace bytewrist::emu
