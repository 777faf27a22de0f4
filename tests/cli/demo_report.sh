#!/usr/bin/env bash
# tools/demo-report on recordings made up with a known answer: the measured circle is the commanded
# one delayed by 0.040 s, so the delay must come out as 0.040 s and the error at each zero crossing
# as R·sin(2π·0.04/T); a recording whose command leaves the workspace makes it fail; plots are written.
set -euo pipefail
SRC=${SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "demo_report: $*" >&2; exit 1; }

make_recordings() {  # DIR RADIUS: circles at 4, 2, 1 s, 3 periods each at 500 Hz, meas = cmd delayed
  python3 - "$1" "$2" <<'PY'
import math, sys
out, radius, lag = sys.argv[1], float(sys.argv[2]), 0.040
for period in (4.0, 2.0, 1.0):
    with open("%s/circle-%gs.csv" % (out, period), "w") as f:
        f.write("t,rpy_cmd_roll,rpy_cmd_pitch,rpy_cmd_yaw,rpy_meas_roll,rpy_meas_pitch,rpy_meas_yaw\n")
        for k in range(int(3 * period * 500)):
            t = k / 500.0
            w = 2 * math.pi / period
            f.write("%.4f,%.6f,%.6f,0,%.6f,%.6f,0\n" % (
                100 + t, radius * math.cos(w * t), radius * math.sin(w * t),
                radius * math.cos(w * (t - lag)), radius * math.sin(w * (t - lag))))
with open(out + "/emu.log", "w") as f:
    f.write("[info] motor 1 (RS05), host 0xFD: inertia 0.0005 kg·m², viscous 0.02 N·m·s/rad\n")
PY
}

mkdir "$out/inside" "$out/outside"
make_recordings "$out/inside" 0.68
report=$(python3 "$SRC/tools/demo-report" --out "$out/inside") || fail "report failed on a good run: $report"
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
if python3 "$SRC/tools/demo-report" --out "$out/outside" --no-plots >"$out/outside.txt" 2>&1; then
  fail "a command beyond the 0.7 rad limit was reported as a success: $(cat "$out/outside.txt")"
fi
grep -q "NO" "$out/outside.txt" || fail "the out-of-limit run is not marked: $(cat "$out/outside.txt")"
echo "out-of-limit commands are reported and fail the demo"
