// What the daemon writes to every drive before it runs it, and reads back: operation control
// (run_mode 0), the drive's own watchdog (canTimeout) and the torque limit. All three live in the
// drive's RAM: a drive that was reset or power-cycled has lost them, so start-up and every enable
// write them again and run a drive only once its read-back (type 17) shows each value.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "bytewrist/robstride/messages.hpp"
#include "bytewrist/robstride/params.hpp"

namespace bytewrist::robstride {

struct DriveSetting {
  std::uint16_t index = 0;
  ParamValue value{};
};

// In the order they are written: the run mode first (a drive changes it only while stopped).
using DriveSetup = std::array<DriveSetting, 3>;
inline constexpr std::size_t kCanTimeoutSetting = 1;  // its place in DriveSetup
inline constexpr int kSetupWrites = 3;                // DriveSetup's size

DriveSetup drive_setup(std::uint32_t can_timeout_ticks, float limit_torque) noexcept;

// The reply is the read-back of `setting` and shows its value.
bool confirms(const DriveSetting& setting, const ReadParamReply& reply) noexcept;

// "canTimeout = 10000"
std::string describe(const DriveSetting& setting);

}  // namespace bytewrist::robstride
