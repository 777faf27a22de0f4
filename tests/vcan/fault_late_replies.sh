#!/usr/bin/env bash
# Late replies: a motor whose replies come 5 ms late (inside the 20 ms period of the test config) is
# tolerated: the daemon stays enabled and keeps tracking. Replies 300 ms late (15 periods) are as
# good as missing: the daemon latches replies_missing for that motor and stops all three; the time
# from the injection to the reaction is measured in cycles. (daemon_fault_late.sh proves the latch
# and the stop; this adds the tolerated case and the detection time.)
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_wrist
period=$(period_s)
enable_and_move 0.2 0.1 0.0
inject "late 1 5ms"
loop_mark
stays_enabled 5
move_to -0.2 0.2 0.4
loop_kept_cycling "replies 5 ms late"
safety_line "fault=late 5ms motor=1 tolerated: stayed enabled and tracked for $ran cycles ($late overruns)"

inject "late 1 300ms"
wait_for_state_fast fault 60
fault_contains "replies_missing: motor 1" || fail "latched '$(status_field 's["fault"]')', expected replies_missing on motor 1"
wait_for_stopped 3
reaction "late 1 300ms" 1
latched=$(within_cycles 'r["reaction_cycles"]' 150 "replies 300 ms late noticed")
stops=$(reaction_field 'max(r["stop_cycles"].values())')
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=late 300ms motor=1 latched=replies_missing reaction=$(reaction_field 'r["reaction"]') after ${latched}cy stops_by=${stops}cy; $checked commanded poses inside the limit (period ${period}s)"
stop_daemon_cleanly
pass "5 ms late tolerated; 300 ms late latched replies_missing after $latched cycles"
