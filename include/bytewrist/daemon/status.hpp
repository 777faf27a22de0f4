// The loop's status record as the socket shows it (docs/protocol.md, "The status object"): every
// field of loop::visit_fields() under its key, plus "realtime" in "loop" and "version", which the
// daemon knows and the loop does not. Runs on the socket thread, never in the loop.
#pragma once

#include <nlohmann/json.hpp>

#include "bytewrist/loop/status_record.hpp"

namespace bytewrist::daemon {

// Names of states, modes and fault bits from the modules' own vocabularies; "fault" is null or the
// reason; non-finite numbers and ages of nothing yet become null (never a NaN on the wire).
nlohmann::json to_status(const loop::StatusRecord& record, bool realtime);

}  // namespace bytewrist::daemon
