#!/usr/bin/env bash
# Jittery replies: up to 10 ms of random extra latency on every motor (half the 20 ms period of
# the test config) is tolerated: the daemon stays enabled and keeps tracking, and the loop keeps
# cycling. Up to 400 ms of jitter (20 periods) on one motor makes most of its replies miss their
# cycle: the daemon latches a fault for that motor and stops all three; the time from the
# injection to the reaction is measured in cycles.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_wrist
period=$(period_s)
enable_and_move 0.2 0.1 0.0
inject "jitter all 10ms"
loop_mark
stays_enabled 5
move_to -0.2 0.2 0.4
loop_kept_cycling "10 ms of jitter"
misses=$(status_field 's["bus"]["reply_misses"]')
safety_line "fault=jitter 10ms all motors tolerated: stayed enabled and tracked for $ran cycles ($late overruns, $misses reply misses counted)"

inject "clear all"
inject "jitter 3 400ms"
wait_for_state_fast fault 60
fault_contains "motor 3" || fail "latched '$(status_field 's["fault"]')', expected a fault of motor 3"
reason=$(status_field 's["fault"].split(":")[0]')
wait_for_stopped 3
reaction "jitter 3 400ms" 3
latched=$(within_cycles 'r["reaction_cycles"]' 150 "400 ms of jitter noticed")
stops=$(reaction_field 'max(r["stop_cycles"].values())')
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=jitter 400ms motor=3 latched=$reason reaction=$(reaction_field 'r["reaction"]') after ${latched}cy stops_by=${stops}cy; $checked commanded poses inside the limit (period ${period}s)"
stop_daemon_cleanly
pass "10 ms jitter tolerated; 400 ms jitter latched $reason after $latched cycles"
