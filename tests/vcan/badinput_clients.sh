#!/usr/bin/env bash
# Misbehaving clients through the real daemon (tests/vcan/lib/ipc_clients.py): a client that
# subscribes at 1 kHz and never reads (dropped by the daemon, while a second connection keeps being
# answered); 300 simultaneous connections on the loopback Unix socket (up to ipc.max_clients
# served, the rest told too_many_clients, none left without an answer, a new one served after);
# a client flooding setpoints as fast as it can, some beyond the limit and some NaN, while a second
# connection's status requests keep being answered. Through all of it the daemon stays enabled,
# the loop keeps cycling, and no frame on the bus commands a pose outside the workspace limit.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

# The loop at SCHED_FIFO as shipped (config/bytewrist.yaml: 80), so that "the loop keeps its rate"
# is tested the way the daemon runs: with normal scheduling on the single CPU of user-mode Linux,
# a burst of socket work takes the CPU from the loop (see docs/SAFETY.md).
write_scenario_config
start_wrist
enable_and_move 0.0 0.0 0.0

# survives NAME WHAT ARGS...: ipc_clients.py NAME ARGS... (its findings in $work/NAME.txt) while the
# loop keeps cycling and the daemon stays enabled; "loop N cycles, M overruns" in $work/NAME.loop.
survives() {
  local name=$1 what=$2
  shift 2
  loop_mark
  python3 "$CLIENTS" "$name" "$SOCK" "$@" >"$work/$name.txt" 2>&1 || fail "$name: $(cat "$work/$name.txt")"
  loop_kept_cycling "$what"
  state_is enabled || fail "left enabled during $what"
  echo "loop $ran cycles, $late overruns" >"$work/$name.loop"
}
survives never-read "a client that never reads"
survives many "300 connections" 300
survives flood "a setpoint flood" 10
# The flood's last setpoint is held.
move_to 0.1 0.2 0.0

cat "$work/never-read.txt" "$work/many.txt" "$work/flood.txt"
checked=$(check_type1_inside_limit 0.7)
safety_line "never-read client: $(grep -o 'answered [0-9]* status' "$work/never-read.txt") requests of another client meanwhile, dropped; $(cat "$work/never-read.loop")"
safety_line "300 connections: $(sed 's/^many: //' "$work/many.txt"); $(cat "$work/many.loop")"
safety_line "setpoint flood: $(sed 's/^flood: //' "$work/flood.txt"); $(cat "$work/flood.loop")"
safety_line "misbehaving clients: $checked commanded poses on the bus, all inside the limit"
stop_daemon_cleanly
pass "never-reading client dropped, 300 connections answered or refused, flood survived with others served; $checked commanded poses inside the limit"
