#!/usr/bin/env bash
# Every motor drops 5 % of its replies at random: the daemon tolerates it (a lost reply is a miss,
# counted, not a fault), stays enabled for 10 s (about 500 cycles) while moving, keeps tracking,
# counts the misses in status, and nothing commanded leaves the workspace limit.
# (daemon_fault_drop.sh shows that losing 95 % latches replies_missing.)
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_wrist
enable_and_move 0.0 0.0 0.0
before=$(status_field 's["bus"]["reply_misses"]')
inject "drop all 0.05"
loop_mark
for pose in "0.3 0.2 0.5" "-0.3 0.3 -0.5" "0.1 -0.4 1.0" "0.0 0.0 0.0"; do
  move_to $pose
  state_is enabled || fail "left enabled with 5 % of replies dropped: $(status_field 's["fault"]')"
done
stays_enabled 4
loop_kept_cycling "5 % dropped replies"
misses=$(($(status_field 's["bus"]["reply_misses"]') - before))
[ "$misses" -gt 0 ] || fail "no reply miss counted although 5 % of the replies were dropped"
rate=$(python3 -c "print(round(100.0 * $misses / (3 * $ran), 1))")
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=drop 5% all motors tolerated: stayed enabled, tracked 4 setpoints over $ran cycles ($late overruns); $misses reply misses counted (${rate}% of the motor-cycles); $checked commanded poses inside the limit"
stop_daemon_cleanly
pass "5 % dropped replies tolerated over $ran cycles, $misses misses counted"
