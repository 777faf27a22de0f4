#!/usr/bin/env bash
# SIGKILL of the enabled daemon: nothing stops the motors but their own canTimeout (set at
# start-up). A probe on the bus (a harmless parameter write, answered with a status) shows each
# motor in run mode before the kill and in reset after it.
source "$(dirname "$0")/lib/common.bash"

write_config
start_wrist
enable_wrist

# probe MOTOR: re-writes canTimeout (0x7028) with the daemon's value, 10000
# ticks, so the probe changes nothing; the reply is a type-2 status carrying the mode.
probe_mode() {
  local motor=$1
  local lines
  lines=$(wc -l <"$capture_dir/bus.log")
  cansend "$IFACE" "$(printf '1200FD%02X' "$motor")#2870000010270000"
  for ((i = 0; i < 50; i++)); do
    mode=$(tail -n +"$((lines + 1))" "$capture_dir/bus.log" | "$CTL" decode --json |
      python3 -c "import json,sys
m=[json.loads(l) for l in sys.stdin]
r=[f for f in m if f.get('type')==2 and f.get('motor')==$motor]
print(r[-1]['mode'] if r else '')")
    [ -n "$mode" ] && { echo "$mode"; return 0; }
    sleep 0.1
  done
  echo none
}
for motor in 1 2 3; do
  [ "$(probe_mode "$motor")" = run ] || fail "motor $motor is not in run mode while enabled"
done
kill -KILL "$daemon_pid"
wait "$daemon_pid" 2>/dev/null || true
daemon_pid=
for motor in 1 2 3; do
  # Each probe is itself a frame that feeds the motor's canTimeout, so probe only after the bus has
  # been quiet for three canTimeouts.
  in_reset() { sleep 1.5; [ "$(probe_mode "$1")" = reset ]; }
  wait_for 30 "motor $motor to drop to reset through its canTimeout" in_reset "$motor"
done
pass "after SIGKILL every motor dropped to reset on its own canTimeout"
