// The emulator's state file: what each drive keeps in its flash (ID, zero, parameters) and where
// its shaft stands, so that a saved setting survives a restart of the emulator as it survives a
// power cycle of a drive. JSON, one entry per drive in the config's order.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "bytewrist/emu/emulated_motor.hpp"

namespace bytewrist::emu_program {

struct KeptDrive {
  emu::DriveFlash flash;
  double shaft_angle = 0;
};

// The drives kept in `path`; none when the file does not exist. An error says what is wrong.
Expected<std::vector<std::optional<KeptDrive>>, std::string> load_drive_state(
    const std::string& path);
// Writes the drives' flash and shafts (atomically: a temporary file renamed over it).
Status<std::string> save_drive_state(const std::string& path,
                                     const std::vector<emu::EmulatedMotor>& motors);

}  // namespace bytewrist::emu_program
