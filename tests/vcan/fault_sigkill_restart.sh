#!/usr/bin/env bash
# SIGKILL of the enabled daemon, then a restart. The drives are switched to active reporting
# (type 24 every 10 ms, spec §3) just before the kill, so the bus itself shows when each one
# dropped out of run mode: the first reset report after the daemon's last frame, which must come
# from the motors' own canTimeout (0.5 s in the test config = 25 cycles, bounded generously). Then
# a new daemon starts: it reaches ready at the pose the wrist was left in (not home), and after
# enable its first operation-control frames command exactly the measured positions (no jump);
# then it tracks again. (daemon_sigkill.sh proves the drop to reset by probing; this measures it
# and adds the restart.)
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_wrist
period=$(period_s)
enable_and_move 0.3 -0.2 0.4
for motor in 1 2 3; do cansend "$IFACE" "$(printf '1800FD%02X' "$motor")#0102030405060100"; done
sleep 0.3
kill -KILL "$daemon_pid"
wait "$daemon_pid" 2>/dev/null || true
daemon_pid=
sleep 2  # four canTimeouts
decoded >/dev/null
python3 "$TIMELINE" last-frame "$work/bus.log" "$work/decoded.jsonl" "$period" >"$work/kill.json"
for motor in 1 2 3; do cansend "$IFACE" "$(printf '1800FD%02X' "$motor")#0102030405060000"; done
dropped=$(python3 -c "
import json, sys
r = json.load(open('$work/kill.json'))
cycles = list(r['reset_cycles'].values())
if None in cycles or min(r['run_reports_after_last_frame'].values()) == 0:
    sys.exit('no reset report from every motor after the kill, or no run report before it: %s' % r)
print(max(cycles), max(r['reset_s'].values()))") || fail "canTimeout not seen on the bus: $(cat "$work/kill.json")"
read -r worst worst_s <<<"$dropped"
python3 -c "import sys; sys.exit(0 if $worst <= 25 + 25 else 1)" ||
  fail "a motor dropped to reset $worst cycles after the daemon's last frame (canTimeout 25)"
python3 -c "import sys; sys.exit(0 if $worst >= 25 - 3 else 1)" ||
  fail "a motor dropped to reset after $worst cycles: before its canTimeout, so not because of it"

# Restart: ready at the pose it was left in, enable without a jump.
mv "$work/daemon.log" "$work/daemon-killed.log"
start_daemon_ready
measured=$(status_field '[round(v, 2) for v in s["rpy_meas"]]')
status_field "max(abs(a - b) for a, b in zip(s['rpy_meas'], [0.3, -0.2, 0.4])) < 0.05" | grep -q True ||
  fail "after the restart the measured pose is $measured, not where the wrist was left"
lines=$(wc -l <"$capture_dir/bus.log")
"$CTL" enable --socket "$SOCK" >/dev/null || fail "enable after the restart was refused"
wait_for_state_fast enabled 30
wait_for 20 "type-1 frames after the re-enable" sh -c \
  "tail -n +$((lines + 1)) '$capture_dir/bus.log' | '$CTL' decode --json | grep -q '\"type\":1'"
tail -n +"$((lines + 1))" "$capture_dir/bus.log" >"$work/after-restart.log"
"$CTL" decode --json <"$work/after-restart.log" >"$work/after-restart.jsonl"
jump=$(python3 - "$work/after-restart.jsonl" <<'PY'
import json, sys
frames = [json.loads(l) for l in open(sys.argv[1])]
worst = 0.0
for motor in (1, 2, 3):
    first = next(i for i, f in enumerate(frames) if f.get("type") == 1 and f.get("motor") == motor)
    before = [f for f in frames[:first] if f.get("type") == 2 and f.get("motor") == motor]
    assert before, f"motor {motor}: no status before its first command"
    worst = max(worst, abs(frames[first]["position"] - before[-1]["position"]))
resolution = 8 * 3.1416 / 65535 * 2  # two steps of the 16-bit position field
assert worst < resolution, f"first command {worst} rad away from the measured position"
print(f"{worst:.5f}")
PY
) || fail "the first commands after the restart are not the measured pose"
move_to 0.0 0.0 0.0
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=SIGKILL of the daemon: every motor reported reset ${worst}cy (${worst_s}s) after the daemon's last frame at the latest (canTimeout 0.5s = 25cy); restart: ready at the left pose $measured, first commands within $jump rad of the measured positions (no jump); $checked commanded poses inside the limit (period ${period}s)"
stop_daemon_cleanly
pass "motors stopped on canTimeout after $worst cycles; restart at the left pose without a jump"
