#!/usr/bin/env bash
# The bus taken down and brought back (`ip link set vcan0 down/up`) while the wrist moves: the
# daemon latches interface_lost within a few cycles (from its flight recorder: the first cycle in
# state fault after the moment the link went down), stays up and answers status; with nothing on
# the bus the motors drop to reset on their own canTimeout (their first statuses after the bus is
# back say reset); clear-fault is refused while the bus is down, accepted once it is back; enable
# and tracking work again. Nothing commanded left the workspace limit.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

# candump -D: keep capturing across the interface going down and up.
start_candump_across_down() {
  candump -L -D "$IFACE" >"$capture_dir/bus.log" 2>"$work/candump.err" &
  candump_pid=$!
  for ((i = 0; i < 100; i++)); do
    cansend "$IFACE" 123#0000000000000000 2>/dev/null || true
    grep -q "123#0000000000000000" "$capture_dir/bus.log" && return 0
    sleep 0.1
  done
  fail "candump did not start capturing"
}

# Whatever happens, the interface is up again when the test ends (the next test may share it).
trap 'status=$?; ip link set dev "$IFACE" up 2>/dev/null; (exit $status); cleanup' EXIT

write_scenario_config
start_emu
start_candump_across_down
start_daemon_ready
period=$(period_s)
enable_and_move 0.2 0.1 0.0
"$CTL" set --socket "$SOCK" -0.2 0.3 0.5 >/dev/null || fail "set refused"
read -r down_at _ </proc/uptime
ip link set dev "$IFACE" down
read -r down_done _ </proc/uptime
wait_for_state_fast fault 30
fault_contains interface_lost || fail "latched '$(status_field 's["fault"]')', expected interface_lost"
wait_for 30 "the flight recorder" test -s "$RECORDER"
# Counted from when `ip` started and from when it returned (starting a process is slow in UML).
latched=$(python3 "$TIMELINE" recorder-latch "$RECORDER" "$down_at" | python3 -c "import json,sys; print(json.load(sys.stdin)['latch_cycles'])")
latched_after=$(python3 "$TIMELINE" recorder-latch "$RECORDER" "$down_done" | python3 -c "import json,sys; print(json.load(sys.stdin)['latch_cycles'])")
[ "$latched_after" -le 10 ] || fail "interface_lost latched $latched_after cycles after the link was down"
if "$CTL" clear-fault --socket "$SOCK" >/dev/null 2>&1; then fail "clear-fault accepted with the bus down"; fi
lines_down=$(wc -l <"$capture_dir/bus.log")
sleep 1.5  # three canTimeouts (0.5 s) without a frame: the motors drop to reset on their own
ip link set dev "$IFACE" up
state_is fault || fail "the fault cleared itself when the bus came back"
first_reset() {
  tail -n +"$((lines_down + 1))" "$capture_dir/bus.log" | "$CTL" decode --json 2>/dev/null |
    python3 -c "
import json, sys
first = {}
for line in sys.stdin:
    f = json.loads(line)
    if f.get('type') == 2 and f['motor'] not in first:
        first[f['motor']] = f['mode']
sys.exit(0 if sorted(first) == [1, 2, 3] and set(first.values()) == {'reset'} else 1)"
}
wait_for 30 "every motor's first status after the bus came back to say reset" first_reset
cleared() { "$CTL" clear-fault --socket "$SOCK" >/dev/null 2>&1; }
wait_for 30 "clear-fault to be accepted once the bus is back" cleared
wait_for_state_fast ready 20
enable_and_move 0.1 -0.2 0.3
checked=$(check_type1_inside_limit 0.7)
safety_line "fault=bus down/up latched=interface_lost ${latched_after}cy after \`ip link set down\` returned (${latched}cy after it started; flight recorder); motors to reset by their canTimeout while the bus was down; clear-fault refused while down, accepted after; re-enabled and tracking; $checked commanded poses inside the limit (period ${period}s)"
stop_daemon_cleanly
pass "bus down latched interface_lost after $latched cycles; recovered after it came back"
