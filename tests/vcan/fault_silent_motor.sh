#!/usr/bin/env bash
# A motor falls silent (unplugged) while the wrist moves: how long the daemon takes to notice, from
# the candump timestamps. It can only notice by the missing replies, so the bound is the feedback
# timeout (timeouts.feedback, 1 s = 50 cycles in the test config) plus a generous slack; then all
# three motors get damping and stop frames, the two that still answer report reset, and nothing
# commanded left the workspace limit. (daemon_fault_silent.sh proves the latch and the stop; this
# adds the detection time in cycles.)
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_wrist
period=$(period_s)
feedback_cycles=$(python3 -c "print(round(1.0 / $period))")
enable_and_move 0.2 0.1 0.0
"$CTL" set --socket "$SOCK" -0.2 0.3 0.5 >/dev/null || fail "set refused"
inject "silent 2"
wait_for_state_fast fault 60
fault_contains "motor 2" || fail "latched '$(status_field 's["fault"]')', expected motor 2"
wait_for_stopped 2
reaction "silent 2" 2
latched=$(within_cycles 'r["reaction_cycles"]' $((feedback_cycles + 25)) "the silent motor noticed")
since_last=$(reaction_field 'r["reaction_after_last_status_cycles"]')
within_cycles 'max(r["stop_cycles"].values())' $((feedback_cycles + 40)) "stop frames to every motor" >/dev/null
stops=$(reaction_field 'max(r["stop_cycles"].values())')
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=silent motor=2 latched=$(status_field 's["fault"].split(":")[0]') reaction=$(reaction_field 'r["reaction"]') after ${latched}cy (${since_last}cy after its last status; feedback timeout ${feedback_cycles}cy) stops_by=${stops}cy; $checked commanded poses inside the limit (period ${period}s)"
pass "silent motor noticed after $latched cycles, all motors stopped"
