#!/usr/bin/env bash
# clear-fault and re-enable: a silent motor latches a fault; clear-fault is refused (exit 4) while
# the motor is still silent, accepted once it answers again; then enable works and the wrist
# starts again from its measured pose.
source "$(dirname "$0")/lib/common.bash"

write_config
start_emu
start_daemon_ready
enable_wrist
inject 'silent 3'
wait_for_state fault 60
fault_contains motor_silent || fail "latched '$(status_field 's["fault"]')', expected motor_silent"
status=0
"$CTL" clear-fault --socket "$SOCK" 2>"$work/refusal.txt" || status=$?
[ "$status" -eq 4 ] || fail "clear-fault with the motor still silent: exit $status, expected 4"
grep -q "still present" "$work/refusal.txt" || fail "the refusal does not say why: $(cat "$work/refusal.txt")"
state_is fault || fail "the fault was cleared while its cause remained"
inject 'clear 3'
cleared() { "$CTL" clear-fault --socket "$SOCK" >/dev/null 2>&1; }
wait_for 30 "clear-fault to be accepted once motor 3 answers" cleared
wait_for_state ready 20
"$CTL" enable --socket "$SOCK" >/dev/null || fail "enable after clear-fault was refused"
wait_for_state enabled 30
"$CTL" set --socket "$SOCK" 0.1 0.1 0.0 >/dev/null || fail "set refused after re-enable"
converged() { status_field "max(abs(a - b) for a, b in zip(s['rpy_meas'], [0.1, 0.1, 0.0])) < 0.03" | grep -q True; }
wait_for 60 "tracking after re-enable" converged
stop_daemon_cleanly
pass "clear-fault refused while the cause remained, accepted after; re-enabled and tracking"
