#!/usr/bin/env bash
# wrist_smoke.sh: the emulated wrist end to end on vcan0 (run it where vcan0 is up: inside
# tools/vcan-run): bytewrist-emu's drives, bytewristd at 200 Hz on them (a user-mode Linux guest's
# every system call costs ~40 us: the margin 0.03 that rate asks for), the Python client enabling
# it and moving it to a pose, bytewristctl's status, a disable, and a clean stop (exit 0).
# The programs are those named by $EMU, $DAEMON, $CTL (default: bytewrist-emu, bytewristd,
# bytewristctl on PATH), each run through $RUN_WITH when set (qemu-aarch64-static for an arm64
# build on another machine); $CONFIG (default /etc/bytewrist/example.yaml) is the config the test
# config is made from; python3 must import bytewrist (installed, or PYTHONPATH=python). Used by
# the install test in a fresh root and by tools/arm64-test.
set -euo pipefail
emu=${EMU:-bytewrist-emu}
daemon=${DAEMON:-bytewristd}
ctl=${CTL:-bytewristctl}
read -r -a with <<<"${RUN_WITH:-}"
work=$(mktemp -d)
pids=()
finish() {
  local status=$?
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  if [ "$status" -ne 0 ]; then
    for log in emu daemon; do echo "--- $log.log (tail)"; tail -n 20 "$work/$log.log" 2>/dev/null || true; done
  fi
  rm -rf "$work"
}
trap finish EXIT

sed -e 's/^\(  interface:\) [a-z0-9]* .*/\1 vcan0/' -e "s|^\(  socket:\) .*|\1 $work/wrist.sock|" \
  -e 's/^\(  local_frames:\) [a-z]* .*/\1 trusted/' \
  -e "s|^\(  path:\) flight-recorder.csv.*|\1 $work/recorder.csv|" \
  -e 's/^\(  rate_hz:\) 500 /\1 200 /' -e 's/^\(  margin:\) 0.02 /\1 0.03 /' \
  "${CONFIG:-/etc/bytewrist/example.yaml}" >"$work/wrist.yaml"
grep -q '^  rate_hz: 200 ' "$work/wrist.yaml" && grep -q '^  interface: vcan0' "$work/wrist.yaml" &&
  grep -q '^  local_frames: trusted' "$work/wrist.yaml"
"${with[@]}" "$ctl" check-config "$work/wrist.yaml"

"${with[@]}" "$emu" --config "$work/wrist.yaml" --iface vcan0 --rt-priority 90 >"$work/emu.log" 2>&1 &
pids+=($!)
for _ in $(seq 600); do grep -q emulating "$work/emu.log" && break; sleep 0.1; done
grep -q emulating "$work/emu.log" || { echo "wrist_smoke: bytewrist-emu did not come up" >&2; exit 1; }
"${with[@]}" "$daemon" --config "$work/wrist.yaml" >"$work/daemon.log" 2>&1 &
daemon_pid=$!
pids+=("$daemon_pid")

python3 - "$work/wrist.sock" <<'PY'
import sys, time, bytewrist
end = time.monotonic() + 120
while True:
    try:
        wrist = bytewrist.connect(sys.argv[1], timeout=10)
        if wrist.status()["state"] == "ready":
            break
        wrist.close()
    except bytewrist.DaemonUnreachable:
        pass
    assert time.monotonic() < end, "the daemon did not become ready"
    time.sleep(0.2)
wrist.enable()
wrist.set(0.0, 0.2, 0.1)
stalls = 0
while True:
    s = wrist.status()
    # A stall of the whole guest (user-mode Linux on a shared host) longer than the motors'
    # canTimeout latches loop_stalled, the daemon's own account of it: cleared and moved again,
    # at most 3 times. Any other fault fails the run.
    if s["fault"] and s["fault"].startswith("loop_stalled") and stalls < 3:
        stalls += 1
        print("wrist_smoke: host stall, not a daemon fault:", s["fault"], "- cleared")
        while wrist.status()["state"] != "ready":
            try:
                wrist.clear_fault()
            except bytewrist.RequestRefused:
                time.sleep(0.2)
        wrist.enable()
        wrist.set(0.0, 0.2, 0.1)
        continue
    assert s["fault"] is None, s["fault"]
    if s["rpy_meas"] and max(abs(a - b) for a, b in zip(s["rpy_meas"], (0, 0.2, 0.1))) < 0.03:
        break
    assert time.monotonic() < end, "not reached: %s" % s["rpy_meas"]
    time.sleep(0.05)
print("wrist_smoke: the Python client moved the wrist to", s["rpy_meas"], "- daemon", s["version"])
PY
"${with[@]}" "$ctl" --socket "$work/wrist.sock" status
"${with[@]}" "$ctl" --socket "$work/wrist.sock" disable
kill -TERM "$daemon_pid"
wait "$daemon_pid"
echo "wrist_smoke: bytewristd stopped: exit 0"
