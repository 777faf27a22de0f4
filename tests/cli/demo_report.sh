#!/usr/bin/env bash
# tools/demo.d/report on recordings made up with a known answer, in the format `bytewristctl circle
# --record` writes, one per period (4, 2, 1, 0.5 s) and mode: the measured circle is the commanded one
# delayed by a known lag per mode, so the delay must come out as that lag and the error at each zero
# crossing as R·sin(2π·lag/T); the share of steady rows flagged trajectory_lagging comes out as made;
# the goals are met by a good run and said to be missed by a slow one; a recording whose command
# leaves the workspace makes the report fail; a plot per period and mode is written.
set -euo pipefail
SRC=${SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "demo_report: $*" >&2; exit 1; }

make_recordings() {  # DIR RADIUS TRAJECTORY_LAG STREAM_LAG: what `circle --record` writes at 500 Hz:
  # a few rows still "ready", a 2 s glide from home onto the circle, 3 periods, a 0.5 s hold. The
  # shaped command trails the command by a quarter of the lag. Trajectory mode flags lagging in the
  # second half of the 0.5 s circle's rows while circling, stream mode never (no trajectory).
  python3 - "$@" <<'PY'
import math, sys
out, radius = sys.argv[1], float(sys.argv[2])
lags = {"trajectory": float(sys.argv[3]), "stream": float(sys.argv[4])}
approach, cycles, hold = 2.0, 3, 0.5

def setpoint(t, period):
    if t < 0:
        return (0.0, 0.0)
    if t < approach:
        w = 0.5 - 0.5 * math.cos(math.pi * t / approach)
        return (w * radius, 0.0)
    phase = 2 * math.pi * (min(t, approach + cycles * period) - approach) / period
    return (radius * math.cos(phase), radius * math.sin(phase))

for period in (4.0, 2.0, 1.0, 0.5):
    for mode, lag in lags.items():
        with open("%s/circle-%gs-%s.csv" % (out, period, mode), "w") as f:
            f.write("t_s,state,rpy_cmd_roll,rpy_cmd_pitch,rpy_cmd_yaw,rpy_meas_roll,rpy_meas_pitch,"
                    "rpy_meas_yaw,rpy_target_roll,rpy_target_pitch,rpy_target_yaw,theta_meas1,"
                    "theta_meas2,theta_meas3,cycles,setpoint_stale,trajectory_lagging\n")
            total = approach + cycles * period + hold
            end = approach + cycles * period
            for k in range(-20, int(total * 500)):
                t = k / 500.0
                state = "ready" if k < 0 else "enabled"
                target, shaped, meas = (setpoint(t, period), setpoint(t - lag / 4, period),
                                        setpoint(t - lag, period))
                flag = ""
                if mode == "trajectory" and 0 <= t <= end:
                    flag = "1" if period == 0.5 and t >= (approach + period + end) / 2 else "0"
                f.write("%.4f,%s,%.6f,%.6f,0,%.6f,%.6f,0,%.6f,%.6f,0,0,4.18879,2.094395,%d,0,%s\n" % (
                    t + 0.04, state, shaped[0], shaped[1], meas[0], meas[1], target[0], target[1],
                    k + 100, flag))
with open(out + "/emu.log", "w") as f:
    f.write("[info] motor 1 (RS05), host 0xFD: inertia 0.0005 kg·m², viscous 0.02 N·m·s/rad\n")
PY
}

# The table's rows: period "s", paper delay and error, trajectory delay, mean, max, worst, radius,
# lagging, stream delay, mean, max, worst, radius, inside.
check_table() {  # REPORT TRAJECTORY_LAG STREAM_LAG
  python3 - "$@" <<'PY'
import math, sys
report, lags = sys.argv[1], {"trajectory": float(sys.argv[2]), "stream": float(sys.argv[3])}
rows = {}
for line in report.splitlines():
    cells = line.split()
    if len(cells) == 16 and cells[1] == "s":
        rows[float(cells[0])] = cells
assert set(rows) == {4.0, 2.0, 1.0, 0.5}, rows
for period, cells in rows.items():
    for mode, first in (("trajectory", 4), ("stream", 10)):
        delay, mean_err, max_err = float(cells[first]), float(cells[first + 1]), float(cells[first + 2])
        expected = 0.68 * math.sin(2 * math.pi * lags[mode] / period)
        assert abs(delay - lags[mode]) <= 0.002, (period, mode, delay)
        assert abs(mean_err - expected) <= 0.002, (period, mode, mean_err, expected)
        assert abs(max_err - expected) <= 0.002, (period, mode, max_err, expected)
    # Half the 0.5 s circle's steady rows flagged; none of the others'; no flag in a stream.
    assert cells[9] == ("50%" if period == 0.5 else "0%"), (period, cells[9])
    assert cells[15] == "yes", cells
assert rows[0.5][3] == "-" and rows[1.0][3] == "0.247", rows
PY
}

mkdir "$out/good" "$out/slow" "$out/outside" "$out/stream-only"
make_recordings "$out/good" 0.68 0.004 0.040
report=$(python3 "$SRC/tools/demo.d/report" --out "$out/good") || fail "report failed on a good run: $report"
echo "$report"
check_table "$report" 0.004 0.040 || fail "the report's numbers are not the known answer"
for period in 4 2 1 0.5; do
  for mode in trajectory stream; do
    [ -s "$out/good/circle-${period}s-$mode.png" ] || fail "no plot circle-${period}s-$mode.png"
  done
done
grep -q "EMULATED MOTORS" <<<"$report" || fail "the report does not say the motors are emulated"
grep -q "motor 1 (RS05), host 0xFD: inertia" <<<"$report" || fail "the emulator's parameters are not reported"
goals=$(grep -A2 "^Goals:" <<<"$report")
grep -q "T = 1 s: error at the zero crossings <= 0.020 rad (max 0.017, mean 0.017): met; worst error <= 0.030 rad (0.017): met" \
  <<<"$goals" || fail "trajectory mode's goal is not reported as met: $goals"
grep -q "T = 4 s 0.043 vs 0.064: met; T = 2 s 0.085 vs 0.127: met; T = 1 s 0.169 vs 0.247: met$" \
  <<<"$goals" || fail "stream mode's goal is not reported as met: $goals"
grep -q "T = 0.5 s, trajectory: .*held back (the daemon said so: lagging in 50% of the steady rows)" \
  <<<"$report" || fail "the limits holding the 0.5 s circle back are not said"

make_recordings "$out/slow" 0.68 0.010 0.080
report=$(python3 "$SRC/tools/demo.d/report" --out "$out/slow" --no-plots) ||
  fail "report failed on a slow run: $report"
check_table "$report" 0.010 0.080 || fail "the slow run's numbers are not the known answer"
goals=$(grep -A2 "^Goals:" <<<"$report")
grep -q "error at the zero crossings <= 0.020 rad (max 0.043, mean 0.043): NOT met; worst error <= 0.030 rad (0.043): NOT met" \
  <<<"$goals" || fail "a missed trajectory goal is not said: $goals"
grep -q "T = 1 s 0.328 vs 0.247: NOT met" <<<"$goals" || fail "a missed stream goal is not said: $goals"
echo "missed goals are said"

make_recordings "$out/stream-only" 0.68 0.004 0.040
rm "$out/stream-only"/circle-*-trajectory.csv
report=$(python3 "$SRC/tools/demo.d/report" --out "$out/stream-only" --modes stream --periods 2 --no-plots) ||
  fail "report failed on one mode and period: $report"
grep -Eq "^ +2 s +≈0.06 +0.127( +-){6} +0.040 " <<<"$report" ||
  fail "the mode left out is not shown as not measured: $report"
grep -q "trajectory mode at T = 1 s: not measured" <<<"$report" || fail "an unmeasured goal is not said"

make_recordings "$out/outside" 0.75 0.004 0.040
if python3 "$SRC/tools/demo.d/report" --out "$out/outside" --no-plots >"$out/outside.txt" 2>&1; then
  fail "a command beyond the 0.7 rad limit was reported as a success: $(cat "$out/outside.txt")"
fi
grep -q " NO$" "$out/outside.txt" || fail "the out-of-limit run is not marked: $(cat "$out/outside.txt")"
echo "out-of-limit commands are reported and fail the demo"
