#!/usr/bin/env bash
# docs/protocol.md's status-field table is the daemon's status object: an emulated wrist (the
# shipped motors behind the emulated USB-CAN module on a pseudo-terminal, natively) is enabled and
# given a trajectory that starts in a minute; its status then names exactly the top-level fields
# the table's first column lists, and inside `motors`, `loop`, `bus` and `trajectory` exactly the
# fields that row lists; the states the `state` row names are the daemon's states
# (src/control/daemon_state.cpp).
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source tree}
fail() { echo "docs_status_fields: FAIL: $*" >&2; exit 1; }
tmp=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  wait
  rm -rf "$tmp"
}
trap cleanup EXIT

cat > "$tmp/wrist.yaml" <<EOF
can: {interface: "robstride-usb:$tmp/tty"}
motors: [{id: 1, kp: 20.0, kd: 0.4}, {id: 2, kp: 20.0, kd: 0.4}, {id: 3, kp: 20.0, kd: 0.4}]
loop: {rate_hz: 250}
workspace: {margin: 0.03}
timeouts: {motor_can_timeout: 0.5}
ipc: {socket: "$tmp/wrist.sock"}
recorder: {path: "$tmp/recorder.csv"}
EOF
"$BUILD/tools/bytewrist-emu" --config "$tmp/wrist.yaml" --adapter-pty "$tmp/tty" --rt-priority 90 \
  > "$tmp/emu.log" 2>&1 &
pids+=($!)
"$BUILD/src/bytewristd" --config "$tmp/wrist.yaml" > "$tmp/daemon.log" 2>&1 &
pids+=($!)

PYTHONPATH=$SRC/python PYTHONDONTWRITEBYTECODE=1 python3 - "$SRC" "$tmp" <<'PY' ||
import json, os, re, sys, time
import bytewrist

src, tmp = sys.argv[1], sys.argv[2]

def wait_for(what, condition, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            value = condition()
            if value:
                return value
        except (bytewrist.BytewristError, OSError):
            pass
        time.sleep(0.1)
    sys.exit("the emulated wrist: no %s within %g s" % (what, timeout))

wrist = wait_for("connection", lambda: bytewrist.connect(tmp + "/wrist.sock"))
wait_for("ready", lambda: wrist.status()["state"] == "ready")
wrist.enable()
wait_for("enabled", lambda: wrist.status()["state"] == "enabled")
wrist.trajectory([(0.0, (0.0, 0.0, 0.0)), (1.0, (0.0, 0.1, 0.0))], t0=time.monotonic() + 60)
status = wait_for("trajectory", lambda: (lambda s: s if s["trajectory"] else None)(wrist.status()))

# The table: | `key`[, `key`...] | what |, under "## The status object".
text = open(src + "/docs/protocol.md", encoding="utf-8").read()
section = text.split("\n## The status object\n", 1)[1].split("\n## ", 1)[0]
rows = {}
for line in section.splitlines():
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) < 2 or not cells[0].startswith("`"):
        continue
    for key in re.findall(r"`([a-z_0-9]+)`", cells[0]):
        rows[key] = cells[1]

problems = []
def compare(where, listed, live):
    if listed != live:
        problems.append("%s: the table lists %s, the daemon has %s (missing from the table: %s; "
                        "not the daemon's: %s)" % (where, sorted(listed), sorted(live),
                                                    sorted(live - listed), sorted(listed - live)))

compare("top level", set(rows), set(status))
for group in ("motors", "loop", "bus", "trajectory"):
    live = status[group][0] if group == "motors" else status[group]
    listed = set(re.findall(r"`([a-z_0-9]+)`", rows.get(group, "")))
    compare(group, listed, set(live))

names = open(src + "/src/control/daemon_state.cpp", encoding="utf-8").read()
code_states = set(re.findall(r'case DaemonState::(\w+):\s*return "\1";', names))
doc_states = set(re.findall(r"[a-z_]+", rows.get("state", "")))
compare("state's values", doc_states, code_states)
if problems:
    sys.exit("\n".join(problems))
print("docs/protocol.md: %d top-level status fields, the %s groups' fields and %d states match "
      "the daemon's" % (len(rows), "motors, loop, bus, trajectory", len(code_states)))
PY
  { tail -n 20 "$tmp/emu.log" "$tmp/daemon.log" >&2; fail "docs/protocol.md's status table and the daemon's status differ"; }
