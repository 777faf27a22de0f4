#!/usr/bin/env bash
# Over-temperature building up under load: the emulated motors run hot (ambient 118 °C, strong
# friction so that every move and every hold costs torque, copper losses scaled up so that heat
# builds within the test's time; bytewrist-emu --ambient/--coulomb/--heating). The wrist is moved
# back and forth until a drive crosses its 135 °C threshold and raises over-temperature on its
# own (nothing injected). The daemon reports the rising temperature in status, latches
# motor_fault_bits over_temperature within a few cycles of the fault reaching the bus, and stops
# all three motors. Nothing commanded left the workspace limit.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_wrist --ambient 118 --coulomb 0.1 --heating 150
period=$(period_s)
start_temp=$(status_field 'max(m["temperature"] for m in s["motors"])')
"$CTL" enable --socket "$SOCK" >/dev/null || fail "enable was refused"
wait_for_state_fast enabled 30
: >"$work/temperatures.txt"
poses=("0.4 0.2 0.8" "-0.3 -0.4 -0.8")
for ((i = 0; i < 120; i++)); do
  state_is enabled || break
  "$CTL" set --socket "$SOCK" ${poses[$((i % 2))]} >/dev/null 2>&1 || break
  sleep 0.5
  status_field 'max(m["temperature"] for m in s["motors"])' >>"$work/temperatures.txt" || true
done
wait_for_state_fast fault 30
fault_contains over_temperature || fail "latched '$(status_field 's["fault"]')', expected over_temperature"
peak=$(sort -g "$work/temperatures.txt" | tail -n 1)
# At least 5 °C of the 17 °C to the threshold seen in status before the fault (samples are 0.5 s
# apart plus a slow guest's status calls; the last ones before the fault can be missed).
python3 -c "import sys; sys.exit(0 if $peak - $start_temp >= 5 else 1)" ||
  fail "the temperature did not build up in status ($start_temp -> $peak °C)"
wait_for_stopped 3
motor=$(status_field 's["fault"].split("(id ")[1].split(")")[0]')
# The fault appears on the bus on its own: the reaction is measured from its first sign there.
decoded >/dev/null
first_fault=$(python3 - "$work/bus.log" "$work/decoded.jsonl" <<'PY'
import json, re, sys
lines = [l for l in open(sys.argv[1], errors="replace") if l.strip()]
frames = [json.loads(l) for l in open(sys.argv[2])]
for line, f in zip(lines, frames):
    if f.get("type") == 21 or (f.get("type") == 2 and f.get("faults")):
        print(re.match(r"\((\d+\.\d+)\)", line).group(1))
        break
PY
)
[ -n "$first_fault" ] || fail "no over-temperature fault frame on the bus"
react=$(python3 - "$work/bus.log" "$work/decoded.jsonl" "$first_fault" "$period" <<'PY'
import json, re, sys
lines = [l for l in open(sys.argv[1], errors="replace") if l.strip()]
frames = [json.loads(l) for l in open(sys.argv[2])]
t0, period = float(sys.argv[3]), float(sys.argv[4])
for line, f in zip(lines, frames):
    t = re.match(r"\((\d+\.\d+)\)", line)
    if t and float(t.group(1)) >= t0 and (f.get("type") == 4 or (f.get("type") == 1 and f.get("kp") == 0)):
        print(round((float(t.group(1)) - t0) / period, 1))
        break
PY
)
[ -n "$react" ] || fail "no damping or stop frame after the over-temperature fault"
python3 -c "import sys; sys.exit(0 if $react <= 10 else 1)" || fail "reaction $react cycles after the fault"
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=over-temperature under load motor=$motor: temperature in status $start_temp -> $peak °C, drive raised over_temperature at 135 °C; latched motor_fault_bits, reaction $react cy after the fault frame; all motors reset; $checked commanded poses inside the limit (period ${period}s)"
stop_daemon_cleanly
pass "over-temperature built up to $peak °C and latched; reaction after $react cycles"
