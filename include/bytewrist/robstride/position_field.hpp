// The 16-bit position field of types 1, 2 and 24 (docs/robstride-protocol.md §4) is a counter that
// wraps: a drive whose shaft is beyond ±P does not clamp its report, the code runs on modulo 2^16,
// so the reported position repeats every 65 536 code steps (2P·65536/65535, just over 8π) while
// the shaft turns on. A hardware-tested driver unwraps it the same way.
#pragma once

#include "bytewrist/robstride/models.hpp"

namespace bytewrist::robstride {

// How far the shaft turns between two reports of the same code (rad).
double position_field_period(const ModelRanges& ranges) noexcept;

// What the field reports for a shaft at `mechanical` (rad, multi-turn): the position itself inside
// [-P, -P + period), else wrapped into it by whole periods.
double wrap_to_position_field(double mechanical, const ModelRanges& ranges) noexcept;

}  // namespace bytewrist::robstride
