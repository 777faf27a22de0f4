#!/usr/bin/env bash
# The online verbs against a fake daemon (a small Python server speaking the socket protocol):
# exit codes 0/3/4, negative positionals, clamping replies, watch, record, circle in both modes
# (--record), play of a CSV and of a recording, and play's file errors (exit 1, nothing sent).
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
state = {"target": [0.0, 0.0, 0.0], "sets": 0, "ttls": [], "trajectories": [], "current": None, "requests": []}
lock = threading.Lock()
def trajectory_pose(now):
    # The newest trajectory that has begun takes over; piecewise linear between its points (the
    # real daemon's interpolation is smoother); held before the first point and after the last.
    begun = [tr for tr in state["trajectories"] if now >= tr["t0"] + tr["points"][0]["t"]]
    tr = begun[-1] if begun else state["current"]
    if tr is None:
        return None
    state["current"] = tr
    points, t = tr["points"], now - tr["t0"]
    if t <= points[0]["t"]:
        return points[0]["rpy"]
    for a, b in zip(points, points[1:]):
        if t <= b["t"]:
            w = (t - a["t"]) / (b["t"] - a["t"])
            return [x + w * (y - x) for x, y in zip(a["rpy"], b["rpy"])]
    return points[-1]["rpy"]
def status():
    t = time.monotonic()
    with lock:
        pose = trajectory_pose(t)
        if pose is not None:
            state["target"] = pose
        target = list(state["target"])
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
            state["ttls"].append(request.get("ttl"))
            state["trajectories"], state["current"] = [], None  # set ends any trajectory
        return {"ok": True, "clamped": clamped, "rpy": rpy}
    if cmd == "trajectory":
        points = request["points"]
        t0 = request.get("t0", time.monotonic())
        with lock:
            state["trajectories"].append({"t0": t0, "points": points})
            state["requests"].append({"t0": request.get("t0"), "n": len(points),
                                      "first": points[0], "last": points[-1], "at": time.monotonic()})
        return {"ok": True, "points": len(points), "t0": t0, "t_end": t0 + points[-1]["t"],
                "clamped": any(math.hypot(p["rpy"][0], p["rpy"][1]) > 0.68 for p in points)}
    if cmd == "requests":
        with lock:
            requests, state["requests"] = state["requests"], []
            return {"ok": True, "requests": requests}
    if cmd == "enable":
        return {"ok": False, "error": "enable refused: a fault is latched (motor 2 silent)"}
    if cmd in ("disable", "clear_fault"):
        return {"ok": True, "state": "ready"}
    if cmd == "sets":
        with lock:
            return {"ok": True, "sets": state["sets"], "ttls": state["ttls"]}
    return {"ok": False, "error": "unknown cmd"}
def serve(conn):
    buffer = b""
    try:
        while True:
            chunk = conn.recv(4096)
            if not chunk:
                return
            buffer += chunk
            if len(buffer) > 512 * 1024:
                conn.sendall(b'{"ok":false,"error":"line too long","code":"too_long"}\n')
                return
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

source "$(dirname "$0")/expect_exit.bash"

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
head -1 "$tmp/record.csv" | grep -q '^t_s,state,rpy_cmd_roll,rpy_cmd_pitch,rpy_cmd_yaw,rpy_meas_roll,rpy_meas_pitch,rpy_meas_yaw,rpy_target_roll' \
  || fail "record CSV header: $(head -1 "$tmp/record.csv")"
rows=$(($(wc -l < "$tmp/record.csv") - 1))
[[ $rows -ge 5 ]] || fail "record wrote only $rows rows in 0.5 s at 100 Hz"

expect_exit 0 "$ctl" circle --json --period 0.5 --cycles 2 --approach 0.2 --rate 100 \
  --record "$tmp/circle.csv" --socket "$sock"
python3 - "$tmp/circle.csv" << 'PY' || fail "circle CSV does not hold the circle"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) >= 20, len(rows)
tilt = [math.hypot(float(r["rpy_cmd_roll"]), float(r["rpy_cmd_pitch"])) for r in rows if r["rpy_cmd_roll"]]
assert max(tilt) > 0.6 and max(tilt) <= 0.68 + 1e-9, max(tilt)
assert all(r["rpy_meas_roll"] != "" for r in rows)
PY
# ask CMD: the fake's answer to {"cmd": CMD} (its own bookkeeping: "sets", "requests").
ask() {
  python3 - "$sock" "$1" << 'PY'
import json, socket, sys
s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
s.connect(sys.argv[1])
s.sendall((json.dumps({"cmd": sys.argv[2]}) + "\n").encode())
buffer = b""
while b"\n" not in buffer:
    buffer += s.recv(65536)
print(buffer.split(b"\n", 1)[0].decode())
PY
}
ask requests > /dev/null  # forget the trajectories of the run above

python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert s["mode"]=="trajectory" and s["requests"]>=1, s' \
  "$tmp/out" || fail "circle's default mode is not trajectory: $(cat "$tmp/out")"

# Trajectory mode: 2201 points at 1000 Hz, so two overlapping chunks of at most 2000 points with
# one t0, sent in order, the first starting at t = 0.
expect_exit 0 "$ctl" circle --json --period 0.5 --cycles 4 --approach 0.2 --rate 1000 --socket "$sock"
ask requests > "$tmp/requests.json"
python3 - "$tmp/out" "$tmp/requests.json" << 'PY' || fail "circle --mode trajectory requests: $(cat "$tmp/requests.json")"
import json, sys
summary = json.load(open(sys.argv[1]))
requests = json.load(open(sys.argv[2]))["requests"]
assert summary["points"] == 2201 and summary["requests"] == 2 == len(requests), (summary, requests)
first, second = requests
assert all(r["n"] <= 2000 for r in requests)
# One t0, sent in order (when they arrive against their times is the machine's: not checked here).
assert first["t0"] == second["t0"] and second["at"] > first["at"], requests
assert first["first"]["t"] == 0 and second["first"]["t"] < first["last"]["t"], requests
assert second["last"]["t"] == 2.2 and second["n"] + first["n"] - 2201 >= 1, requests
PY

expect_exit 0 "$ctl" set --ttl 0.25 --socket "$sock" 0 0.1 0
python3 -c 'import json,sys; t=json.loads(sys.argv[1])["ttls"]; assert t[-1]==0.25, t' "$(ask sets)" \
  || fail "set --ttl 0.25 did not send its ttl: $(ask sets)"

sets_before=$(ask sets)
expect_exit 0 "$ctl" circle --json --mode stream --period 0.5 --cycles 1 --approach 0.1 --rate 100 --socket "$sock"
python3 - "$tmp/out" "$sets_before" "$(ask sets)" "$(ask requests)" << 'PY' || fail "circle --mode stream: $(cat "$tmp/out")"
import json, sys
summary = json.load(open(sys.argv[1]))
sets = json.loads(sys.argv[3])["sets"] - json.loads(sys.argv[2])["sets"]
assert summary["mode"] == "stream" and "setpoints_clamped" in summary, summary
assert sets == 61, sets  # t = 0, 0.01, ... 0.6 s
# A dead-man on each set: 3 periods of 100 Hz, at least 50 ms; the last, the stream's end, is held.
ttls = json.loads(sys.argv[3])["ttls"][-61:]
assert ttls == [0.2] * 60 + [None], ttls
assert json.loads(sys.argv[4])["requests"] == [], "stream mode sent a trajectory"
PY

expect_exit 1 "$ctl" circle --mode bogus --socket "$sock"
grep -q 'circle: --mode is trajectory or stream, not "bogus"' "$tmp/err" || fail "circle --mode bogus: $(cat "$tmp/err")"

printf 't,roll,pitch,yaw\n10.0,0,0,0\n10.5,0.1,-0.2,0.3\n11.0,0.2,0,-0.1\n' > "$tmp/plain.csv"
expect_exit 0 "$ctl" play --json --socket "$sock" "$tmp/plain.csv"
python3 - "$tmp/out" "$(ask requests)" << 'PY' || fail "play of a t,roll,pitch,yaw CSV: $(cat "$tmp/out")"
import json, sys
summary, requests = json.load(open(sys.argv[1])), json.loads(sys.argv[2])["requests"]
assert summary["points"] == 3 and summary["duration"] == 1.0, summary
assert len(requests) == 1 and requests[0]["n"] == 3, requests
assert requests[0]["first"] == {"t": 0.0, "rpy": [0.0, 0.0, 0.0]}, requests
assert requests[0]["last"] == {"t": 1.0, "rpy": [0.2, 0.0, -0.1]}, requests
PY

# A recording replays its targets, only the rows in state enabled.
python3 - "$tmp/circle.csv" "$tmp/recorded.csv" << 'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
rows[0]["state"] = "ready"  # skipped on replay
with open(sys.argv[2], "w", newline="") as out:
    writer = csv.DictWriter(out, fieldnames=list(rows[0].keys()), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows[:40])
PY
expect_exit 0 "$ctl" play --json --socket "$sock" "$tmp/recorded.csv" --record "$tmp/replay.csv"
python3 - "$tmp/out" "$(ask requests)" "$tmp/recorded.csv" << 'PY' || fail "play of a recording: $(cat "$tmp/out")"
import csv, json, sys
summary, requests = json.load(open(sys.argv[1])), json.loads(sys.argv[2])["requests"]
rows = list(csv.DictReader(open(sys.argv[3])))[1:]
assert summary["points"] == 39 and summary["rows"] > 0, summary
first = [float(rows[0][k]) for k in ("rpy_target_roll", "rpy_target_pitch", "rpy_target_yaw")]
assert len(requests) == 1 and requests[0]["n"] == 39 and requests[0]["first"]["rpy"] == first, requests
PY
[[ $(($(wc -l < "$tmp/replay.csv") - 1)) -gt 0 ]] || fail "play --record wrote no rows"

# play's file errors: exit 1 naming the line and what is wrong, and nothing sent.
expect_play_error() {  # expect_play_error MESSAGE CSV-TEXT
  printf "$2" > "$tmp/bad.csv"
  expect_exit 1 "$ctl" play --socket "$sock" "$tmp/bad.csv"
  grep -qF "play: $tmp/bad.csv: $1" "$tmp/err" || fail "play of '$2': $(cat "$tmp/err"), expected '$1'"
}
expect_play_error "line 1: no column yaw" 't,roll,pitch\n0,0,0\n'
expect_play_error "line 1: no column t" 'time,roll,pitch,yaw\n0,0,0,0\n'
expect_play_error "line 3: t 0.5 is not after line 2's: times must increase" 't,roll,pitch,yaw\n0.5,0,0,0\n0.5,0,0,0\n'
expect_play_error "line 4: t 0.2 is not after line 3's: times must increase" 't,roll,pitch,yaw\n0,0,0,0\n0.4,0,0,0\n0.2,0,0,0\n'
expect_play_error "line 2: pitch 'abc' is not a finite number" 't,roll,pitch,yaw\n0,0,abc,0\n'
expect_play_error "line 2: t 'nan' is not a finite number" 't,roll,pitch,yaw\nnan,0,0,0\n'
expect_play_error "line 3: 3 cells, the header has 4" 't,roll,pitch,yaw\n0,0,0,0\n1,0,0\n'
expect_play_error "no row in state enabled to play" 't_s,state,rpy_target_roll,rpy_target_pitch,rpy_target_yaw\n0,ready,0,0,0\n'
expect_exit 1 "$ctl" play --socket "$sock" "$tmp/missing.csv"
grep -qF "play: cannot read $tmp/missing.csv" "$tmp/err" || fail "play of a missing file: $(cat "$tmp/err")"
[[ $(ask requests) == '{"ok": true, "requests": []}' ]] || fail "a bad file sent a trajectory: $(ask requests)"

expect_exit 3 "$ctl" play --socket "$tmp/nobody.sock" "$tmp/plain.csv"
echo "online_verbs: ok"
