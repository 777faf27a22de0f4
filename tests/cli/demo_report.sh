#!/usr/bin/env bash
# tools/demo.d/report on recordings made up with a known answer, in the format `bytewristctl circle
# --record` writes: the measured circle is the commanded one delayed by 0.040 s, so the delay must come
# out as 0.040 s and the error at each zero crossing as R·sin(2π·0.04/T); a recording whose command
# leaves the workspace makes it fail; plots are written.
set -euo pipefail
SRC=${SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "demo_report: $*" >&2; exit 1; }

make_recordings() {  # DIR RADIUS: what `circle --record` writes at 500 Hz for periods 4, 2, 1 s:
  # a few rows still "ready", a 2 s glide from home onto the circle, 3 periods, a 0.5 s hold. The
  # shaped command trails the setpoint by 0.010 s, the measured pose by 0.040 s.
  python3 - "$1" "$2" <<'PY'
import math, sys
out, radius = sys.argv[1], float(sys.argv[2])
approach, cycles, hold = 2.0, 3, 0.5

def setpoint(t, period):
    if t < 0:
        return (0.0, 0.0)
    if t < approach:
        w = 0.5 - 0.5 * math.cos(math.pi * t / approach)
        return (w * radius, 0.0)
    phase = 2 * math.pi * (min(t, approach + cycles * period) - approach) / period
    return (radius * math.cos(phase), radius * math.sin(phase))

for period in (4.0, 2.0, 1.0):
    with open("%s/circle-%gs.csv" % (out, period), "w") as f:
        f.write("t,state,roll_cmd,pitch_cmd,yaw_cmd,roll_meas,pitch_meas,yaw_meas,roll_target,"
                "pitch_target,yaw_target,theta1_meas,theta2_meas,theta3_meas,cycles,setpoint_stale\n")
        total = approach + cycles * period + hold
        for k in range(-20, int(total * 500)):
            t = k / 500.0
            state = "ready" if k < 0 else "enabled"
            target, shaped, meas = setpoint(t, period), setpoint(t - 0.010, period), setpoint(t - 0.040, period)
            f.write("%.4f,%s,%.6f,%.6f,0,%.6f,%.6f,0,%.6f,%.6f,0,0,4.18879,2.094395,%d,0\n" % (
                t + 0.04, state, shaped[0], shaped[1], meas[0], meas[1], target[0], target[1], k + 100))
with open(out + "/emu.log", "w") as f:
    f.write("[info] motor 1 (RS05), host 0xFD: inertia 0.0005 kg·m², viscous 0.02 N·m·s/rad\n")
PY
}

mkdir "$out/inside" "$out/outside"
make_recordings "$out/inside" 0.68
report=$(python3 "$SRC/tools/demo.d/report" --out "$out/inside") || fail "report failed on a good run: $report"
echo "$report"
python3 - "$report" <<'PY' || fail "the report's numbers are not the known answer"
import math, sys
rows = {}
for line in sys.argv[1].splitlines():
    cells = line.split()
    if len(cells) >= 10 and cells[1] == "s" and cells[0] in ("4", "2", "1"):
        rows[float(cells[0])] = cells
assert set(rows) == {4.0, 2.0, 1.0}, rows
for period, cells in rows.items():
    delay, mean_err, max_err, inside = float(cells[2]), float(cells[4]), float(cells[5]), cells[-1]
    expected = 0.68 * math.sin(2 * math.pi * 0.040 / period)
    assert abs(delay - 0.040) <= 0.002, (period, delay)
    assert abs(mean_err - expected) <= 0.002 and abs(max_err - expected) <= 0.002, (period, mean_err, expected)
    assert inside == "yes", cells
PY
for period in 4 2 1; do
  [ -s "$out/inside/circle-${period}s.png" ] || fail "no plot circle-${period}s.png"
done
grep -q "EMULATED MOTORS" <<<"$report" || fail "the report does not say the motors are emulated"
grep -q "motor 1 (RS05), host 0xFD: inertia" <<<"$report" || fail "the emulator's parameters are not reported"

make_recordings "$out/outside" 0.75
if python3 "$SRC/tools/demo.d/report" --out "$out/outside" --no-plots >"$out/outside.txt" 2>&1; then
  fail "a command beyond the 0.7 rad limit was reported as a success: $(cat "$out/outside.txt")"
fi
grep -q "NO" "$out/outside.txt" || fail "the out-of-limit run is not marked: $(cat "$out/outside.txt")"
echo "out-of-limit commands are reported and fail the demo"
