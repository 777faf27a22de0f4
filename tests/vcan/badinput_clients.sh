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

loop_mark
python3 "$CLIENTS" never-read "$SOCK" >"$work/never-read.txt" 2>&1 ||
  fail "never-read: $(cat "$work/never-read.txt")"
loop_kept_cycling "a client that never reads"
ran1=$ran
late1=$late
state_is enabled || fail "left enabled during the never-reading client"

loop_mark
python3 "$CLIENTS" many "$SOCK" 300 >"$work/many.txt" 2>&1 || fail "many: $(cat "$work/many.txt")"
loop_kept_cycling "300 connections"
ran2=$ran
late2=$late
state_is enabled || fail "left enabled during 300 connections"

loop_mark
python3 "$CLIENTS" flood "$SOCK" 10 >"$work/flood.txt" 2>&1 || fail "flood: $(cat "$work/flood.txt")"
loop_kept_cycling "a setpoint flood"
ran3=$ran
late3=$late
state_is enabled || fail "left enabled during the setpoint flood"
# The flood's last setpoint is held.
move_to 0.1 0.2 0.0

cat "$work/never-read.txt" "$work/many.txt" "$work/flood.txt"
decoded >/dev/null
checked=$(check_type1_inside_limit 0.7)
safety_line "never-read client: $(grep -o 'answered [0-9]* status' "$work/never-read.txt") requests of another client meanwhile, dropped; loop $ran1 cycles, $late1 overruns"
safety_line "300 connections: $(sed 's/^many: //' "$work/many.txt"); loop $ran2 cycles, $late2 overruns"
safety_line "setpoint flood: $(sed 's/^flood: //' "$work/flood.txt"); loop $ran3 cycles, $late3 overruns"
safety_line "misbehaving clients: $checked commanded poses on the bus, all inside the limit"
stop_daemon
status=$daemon_status
[ "$status" -eq 0 ] || fail "bytewristd exited $status on SIGTERM"
pass "never-reading client dropped, 300 connections answered or refused, flood survived with others served; $checked commanded poses inside the limit"
