#!/usr/bin/env bash
# Bad requests through the real daemon, table-driven (tests/vcan/lib/ipc_clients.py `table`):
# malformed and oversized JSON, wrong types, NaN/inf/huge numbers, unknown commands and fields,
# not-an-object, invalid UTF-8, NUL bytes, deep nesting, sent to the enabled daemon on one
# connection. Each gets its specific error code (or, for a finite setpoint beyond the limit, an ok
# reply that says it was clamped, with the clamped pose); an oversized line is answered too_long
# and that connection closed; the same connection is still served afterwards. Meanwhile the loop
# keeps cycling, the daemon stays enabled, and no operation-control frame on the bus commands a
# pose outside the workspace limit (decoded from candump, FK of the inverse actuation map).
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

# The loop at SCHED_FIFO as shipped (config/bytewrist.yaml: 80), so that "the loop keeps its rate"
# is tested the way the daemon runs: with normal scheduling on the single CPU of user-mode Linux,
# a burst of socket work takes the CPU from the loop (see docs/SAFETY.md).
write_scenario_config
start_wrist
enable_and_move 0.1 0.1 0.0
loop_mark
python3 "$CLIENTS" table "$SOCK" >"$work/table.txt" 2>&1 || {
  cat "$work/table.txt" >&2
  fail "a bad request did not get the reply it must get"
}
cat "$work/table.txt"
loop_kept_cycling "the bad requests"
state_is enabled || fail "the daemon left enabled: $(status_field 's["state"], s["fault"]')"
# The last request of the table was an inside setpoint: the wrist goes there.
move_to 0.0 0.3 0.2
checked=$(check_type1_inside_limit 0.7)
cases=$(grep -c '^ok ' "$work/table.txt")
safety_line "bad requests: $cases cases answered as specified; loop ran $ran cycles with $late overruns meanwhile; $checked commanded poses on the bus, all inside the limit"
stop_daemon_cleanly
pass "$cases bad requests answered as specified; the loop kept cycling; $checked commanded poses inside the limit"
