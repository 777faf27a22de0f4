#!/usr/bin/env bash
# Set-point tracking: after enable, a setpoint moves the wrist and the measured rpy (FK of the
# emulated motors' positions) converges onto it; then a second setpoint, with yaw crossing pi.
source "$(dirname "$0")/lib/common.bash"

write_config
start_emu
start_daemon_ready
enable_wrist

converged() {
  status_field "max(abs(a - b) for a, b in zip(s['rpy_meas'], [$1, $2, $3])) < 0.03" | grep -q True
}
reply=$("$CTL" set --socket "$SOCK" --json 0.3 -0.2 0.5) || fail "set refused"
echo "$reply" | grep -q '"clamped":false' || fail "an inside setpoint was reported clamped: $reply"
wait_for 60 "the measured rpy to converge onto 0.3 -0.2 0.5" converged 0.3 -0.2 0.5
"$CTL" set --socket "$SOCK" 0.1 0.2 3.0 >/dev/null || fail "set refused"
wait_for 60 "the measured rpy to converge onto 0.1 0.2 3.0" converged 0.1 0.2 3.0
# -3.0 is 0.28 rad further on across pi: the yaw goes the short way, multi-turn (2pi - 3).
"$CTL" set --socket "$SOCK" 0.1 0.2 -3.0 >/dev/null || fail "set refused"
wait_for 60 "the measured yaw to cross pi the short way" converged 0.1 0.2 3.2831853
stop_daemon_cleanly
pass "tracked three setpoints, yaw across pi the short way"
