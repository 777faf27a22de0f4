#!/usr/bin/env bash
# The paper's motion-range test against the emulator: `bytewristctl circle --period 2 --cycles 2
# --record out.csv` runs through the daemon; the CSV holds commanded and measured rpy at loop rate;
# the measured tilt follows the circle; every frame on the bus stays inside the workspace limit.
source "$(dirname "$0")/lib/common.bash"

write_config
start_wrist
enable_wrist
"$CTL" circle --socket "$SOCK" --period 2 --cycles 2 --record "$work/circle.csv" >"$work/circle.log" 2>&1 ||
  fail "circle failed: $(tail -3 "$work/circle.log")"
python3 - "$work/circle.csv" <<'PY' || fail "the circle recording is wrong"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) > 50, len(rows)
for name in ("roll_cmd", "pitch_cmd", "roll_meas", "pitch_meas"):
    assert name in rows[0], (name, list(rows[0]))
tilts = [math.hypot(float(r["roll_meas"]), float(r["pitch_meas"])) for r in rows
         if r["roll_meas"] and r["state"] == "enabled"]
assert max(tilts) > 0.6, max(tilts)
assert max(tilts) < 0.7, max(tilts)
cycles = [int(r["cycles"]) for r in rows if r["cycles"]]
print(f"{len(rows)} rows, loop cycles {cycles[0]}..{cycles[-1]}, tilt up to {max(tilts):.3f} rad")
PY
checked=$(check_type1_inside_limit 0.7)
stop_daemon_cleanly
pass "circle recorded; $checked commanded poses inside the limit"
