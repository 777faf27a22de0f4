#!/usr/bin/env bash
# Issue 4's acceptance: `bytewristctl circle --period 2 --cycles 2 --record out.csv` against the
# emulator (bytewrist-emu + bytewristd on vcan) runs, and the CSV holds commanded and measured rpy at
# loop rate. Also: status, enable, set, record and the exit code 3 once the daemon is gone.
source "$(dirname "$0")/common.bash"

# The shipped config with a slower loop and looser feedback timeout: this test is about the CLI, and
# user-mode Linux on a busy CI machine cannot hold 500 Hz with a 20 ms feedback deadline.
sed -e 's/^  rate_hz: 500 .*/  rate_hz: 100/' -e 's/^  feedback: 0.02 .*/  feedback: 0.3/' \
  -e 's/^  motor_can_timeout: 0.1 .*/  motor_can_timeout: 1.0/' "$CONFIG" > "$work/relaxed.yaml"
CONFIG=$work/relaxed.yaml
"$CTL" check-config "$CONFIG" > /dev/null || fail "the relaxed config is invalid"
grep -q '^  rate_hz: 100$' "$CONFIG" || fail "the relaxed config did not take"

EMU_LOG_LEVEL=info start_emu  # no per-frame log lines: each is a write to the host in UML
"$BUILD/src/bytewristd" --config "$CONFIG" --socket "$work/wrist.sock" 2> "$work/daemon.log" &
daemon_pid=$!
started+=("$daemon_pid")
sock=(--socket "$work/wrist.sock")

# awk, not python: starting an interpreter per poll is slow inside user-mode Linux.
state() { "$CTL" status "${sock[@]}" 2> /dev/null | awk '/^state /{print $2; exit}' || true; }
wait_state() {  # wait_state NAME: up to 20 s; a latched fault ends the wait at once
  local i now
  for i in $(seq 200); do
    now=$(state)
    [ "$now" = "$1" ] && return 0
    [ "$now" = fault ] && return 1
    sleep 0.1
  done
  return 1
}
wait_state ready || { tail -n 30 "$work/daemon.log" >&2; fail "the daemon did not become ready (state $(state))"; }
pass "daemon ready"

"$CTL" enable "${sock[@]}" > /dev/null || fail "enable refused: $(tail -n 5 "$work/daemon.log")"
wait_state enabled || { tail -n 30 "$work/daemon.log" >&2; fail "the daemon did not reach enabled (state $(state))"; }
pass "enabled"

"$CTL" set "${sock[@]}" 0.1 -0.1 0 > /dev/null || fail "set failed"
"$CTL" circle --period 2 --cycles 2 --record "$work/out.csv" "${sock[@]}" > "$work/circle.out" \
  || fail "circle failed: $(cat "$work/circle.out")"
pass "circle: $(cat "$work/circle.out")"

rate=$("$CTL" status --json "${sock[@]}" | grep -o '"rate_hz":[0-9.]*' | cut -d: -f2)
python3 - "$work/out.csv" "$rate" << 'PY' || fail "the circle CSV does not hold the run"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
rate = float(sys.argv[2])
assert len(rows) > 100, "only %d rows" % len(rows)
for key in ("t", "roll_cmd", "pitch_cmd", "yaw_cmd", "roll_meas", "pitch_meas", "yaw_meas"):
    assert all(r[key] != "" for r in rows), "empty %s cells" % key
cmd_tilt = [math.hypot(float(r["roll_cmd"]), float(r["pitch_cmd"])) for r in rows]
meas_tilt = [math.hypot(float(r["roll_meas"]), float(r["pitch_meas"])) for r in rows]
assert max(cmd_tilt) <= 0.7, "commanded tilt %.4f beyond the workspace" % max(cmd_tilt)
assert max(cmd_tilt) > 0.6, "the circle was not commanded (max tilt %.3f)" % max(cmd_tilt)
assert max(meas_tilt) > 0.5, "the wrist did not follow (max measured tilt %.3f)" % max(meas_tilt)
cycles = [int(r["cycles"]) for r in rows]
steps = sorted(b - a for a, b in zip(cycles, cycles[1:]))
assert steps[0] >= 1, "a loop cycle recorded twice"
span = float(rows[-1]["t"]) - float(rows[0]["t"])
print("rows %d over %.2f s (loop %.0f Hz: %.0f%% of cycles), median cycle step %d"
      % (len(rows), span, rate, 100.0 * len(rows) / max(1.0, span * rate), steps[len(steps) // 2]))
PY
pass "circle CSV holds commanded and measured rpy"

"$CTL" record --duration 0.5 "${sock[@]}" "$work/rec.csv" > /dev/null || fail "record failed"
[ "$(head -1 "$work/rec.csv" | cut -d, -f1-3)" = "t,state,roll_cmd" ] || fail "record header"
pass "record"

kill -TERM "$daemon_pid"
wait "$daemon_pid" || fail "the daemon exited non-zero on SIGTERM"
set +e
"$CTL" status "${sock[@]}" 2> /dev/null
rc=$?
set -e
[ "$rc" -eq 3 ] || fail "status without a daemon exited $rc, not 3"
pass "exit 3 once the daemon is gone"
