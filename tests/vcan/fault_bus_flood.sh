#!/usr/bin/env bash
# Another node floods the bus: cangen sends standard frames back to back (-g 0, bounded count)
# while the wrist moves. On vcan there is no arbitration, so the daemon's frames still get through:
# its receive filters keep the flood out of its socket, the emulator ignores standard frames, and
# the daemon stays enabled, keeps cycling and keeps tracking; nothing commanded leaves the limit.
# (On a real bus a flood of higher-priority frames would starve the replies: that is the
# replies_missing / motor_silent path the other fault tests cover.)
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

# (cangen stands in for another node, but inside user-mode Linux it runs on the daemon's one CPU:
# with the loop at normal priority its busy loop starved the daemon for half a second, long
# enough for the motors' own canTimeout to drop them out of run mode. The scenario config's
# SCHED_FIFO loop is what a real robot runs.)
write_scenario_config
start_wrist
enable_and_move 0.0 0.0 0.0
loop_mark
rx_before=$(status_field 's["bus"]["rx_frames"]')
cangen "$IFACE" -g 0 -n 30000 -i -L 8 >/dev/null 2>&1 &
flood_pid=$!
"$CTL" set --socket "$SOCK" 0.3 -0.3 0.6 >/dev/null || fail "set refused during the flood"
move_to 0.3 -0.3 0.6
state_is enabled || fail "left enabled during the flood: $(status_field 's["fault"]')"
wait "$flood_pid" || fail "cangen failed"
loop_kept_cycling "the bus flood"
state_is enabled || fail "left enabled during the flood: $(status_field 's["fault"]')"
rx=$(($(status_field 's["bus"]["rx_frames"]') - rx_before))
flood=$(grep -c ' [0-7][0-9A-F][0-9A-F]#' "$capture_dir/bus.log" || true)
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=bus flood (cangen -g 0, $flood standard frames seen by candump) tolerated: stayed enabled, tracked, loop $ran cycles ($late overruns), the daemon received $rx frames meanwhile (its filters pass only its motors' replies); $checked commanded poses inside the limit"
stop_daemon_cleanly
pass "flood of $flood frames tolerated; tracking went on"
