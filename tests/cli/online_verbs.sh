#!/usr/bin/env bash
# The online verbs against a fake daemon (a small Python server speaking the socket protocol):
# exit codes 0/3/4, negative positionals, clamping replies, watch, record and circle --record.
set -euo pipefail
ctl="${BUILD:?}/tools/bytewristctl"
tmp=$(mktemp -d)
sock="$tmp/fake.sock"
fake_pid=""
cleanup() {
  if [[ -n "$fake_pid" ]]; then kill "$fake_pid" 2> /dev/null || true; wait "$fake_pid" 2> /dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > "$tmp/fake.py" << 'PY'
import json, math, os, socket, sys, threading, time
path = sys.argv[1]
state = {"target": [0.0, 0.0, 0.0], "sets": 0}
lock = threading.Lock()
def status():
    with lock:
        target = list(state["target"])
    t = time.monotonic()
    return {"ok": True, "t": t, "state": "enabled", "rpy_target": target, "rpy_cmd": target,
            "rpy_meas": target, "theta_meas": [0.0, 4.18879, 2.09440], "motors": [], "fault": None,
            "loop": {"rate_hz": 100.0, "cycles": int(t * 100), "overruns": 0},
            "setpoint_stale": False, "setpoint_age_ms": 1.0}
def reply(request):
    cmd = request.get("cmd")
    if cmd == "status":
        return status()
    if cmd == "set":
        rpy = request["rpy"]
        tilt = math.hypot(rpy[0], rpy[1])
        clamped = tilt > 0.68
        if clamped:
            rpy = [rpy[0] * 0.68 / tilt, rpy[1] * 0.68 / tilt, rpy[2]]
        with lock:
            state["target"] = rpy
            state["sets"] += 1
        return {"ok": True, "clamped": clamped, "rpy": rpy}
    if cmd == "enable":
        return {"ok": False, "error": "enable refused: a fault is latched (motor 2 silent)"}
    if cmd in ("disable", "clear_fault"):
        return {"ok": True, "state": "ready"}
    if cmd == "sets":
        with lock:
            return {"ok": True, "sets": state["sets"]}
    return {"ok": False, "error": "unknown cmd"}
def serve(conn):
    buffer = b""
    try:
        while True:
            chunk = conn.recv(4096)
            if not chunk:
                return
            buffer += chunk
            while b"\n" in buffer:
                line, buffer = buffer.split(b"\n", 1)
                request = json.loads(line)
                if request.get("cmd") == "subscribe":
                    conn.sendall((json.dumps({"ok": True, "subscribed": True}) + "\n").encode())
                    period = 1.0 / request["hz"]
                    due = time.monotonic()
                    while True:
                        due += period
                        time.sleep(max(0.0, due - time.monotonic()))
                        conn.sendall((json.dumps(status()) + "\n").encode())
                conn.sendall((json.dumps(reply(request)) + "\n").encode())
    except (BrokenPipeError, ConnectionResetError):
        pass
    finally:
        conn.close()
server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
server.bind(path)
server.listen(16)
while True:
    conn, _ = server.accept()
    threading.Thread(target=serve, args=(conn,), daemon=True).start()
PY
python3 "$tmp/fake.py" "$sock" &
fake_pid=$!
for _ in $(seq 100); do [[ -S "$sock" ]] && break; sleep 0.1; done
[[ -S "$sock" ]] || fail "the fake daemon did not start"

expect_exit() {  # expect_exit CODE CMD...: runs CMD, checks its exit status, keeps stderr in $tmp/err
  local want=$1; shift
  set +e
  "$@" > "$tmp/out" 2> "$tmp/err"
  local rc=$?
  set -e
  [[ $rc -eq $want ]] || fail "$* exited $rc, expected $want; stderr: $(cat "$tmp/err")"
}

expect_exit 0 "$ctl" status --socket "$sock"
grep -q '^state enabled' "$tmp/out" || fail "status text lacks the state: $(cat "$tmp/out")"

expect_exit 0 "$ctl" status --json --socket "$sock"
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["state"]=="enabled"' "$tmp/out" \
  || fail "status --json is not the status object: $(cat "$tmp/out")"

expect_exit 0 "$ctl" set --json --socket "$sock" -0.1 0.2 -0.3
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["rpy"]==[-0.1,0.2,-0.3] and r["clamped"] is False' "$tmp/out" \
  || fail "set with negative positionals: $(cat "$tmp/out")"

expect_exit 0 "$ctl" set --socket "$sock" 2 0 0
grep -q 'clamped onto the workspace limit' "$tmp/out" || fail "set did not report the clamp: $(cat "$tmp/out")"

expect_exit 4 "$ctl" enable --socket "$sock"
grep -q 'a fault is latched (motor 2 silent)' "$tmp/err" || fail "refusal message missing: $(cat "$tmp/err")"

expect_exit 0 "$ctl" clear-fault --socket "$sock"
expect_exit 3 "$ctl" status --socket "$tmp/nobody.sock"
grep -q 'cannot reach the daemon' "$tmp/err" || fail "unreachable message missing: $(cat "$tmp/err")"

expect_exit 0 "$ctl" watch --json --count 3 --hz 50 --socket "$sock"
[[ $(wc -l < "$tmp/out") -eq 3 ]] || fail "watch --count 3 printed $(wc -l < "$tmp/out") lines"

expect_exit 0 "$ctl" record --duration 0.5 --socket "$sock" "$tmp/record.csv"
head -1 "$tmp/record.csv" | grep -q '^t,state,roll_cmd,pitch_cmd,yaw_cmd,roll_meas,pitch_meas,yaw_meas' \
  || fail "record CSV header: $(head -1 "$tmp/record.csv")"
rows=$(($(wc -l < "$tmp/record.csv") - 1))
[[ $rows -ge 5 ]] || fail "record wrote only $rows rows in 0.5 s at 100 Hz"

expect_exit 0 "$ctl" circle --json --period 0.5 --cycles 2 --approach 0.2 --rate 100 \
  --record "$tmp/circle.csv" --socket "$sock"
python3 - "$tmp/circle.csv" << 'PY' || fail "circle CSV does not hold the circle"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) >= 20, len(rows)
tilt = [math.hypot(float(r["roll_cmd"]), float(r["pitch_cmd"])) for r in rows if r["roll_cmd"]]
assert max(tilt) > 0.6 and max(tilt) <= 0.68 + 1e-9, max(tilt)
assert all(r["roll_meas"] != "" for r in rows)
PY
echo "online_verbs: ok"
