#!/usr/bin/env bash
# bytewrist-view's server without a browser or a daemon: a bad --listen, a bad config or a file
# that is not a recorder CSV stop it with a sentence; served, every answer carries the
# Content-Security-Policy, the page and its libraries come from the program, /api/live says which
# socket has no daemon, a control request is refused (403, with why) without --control and, with
# it, without the printed token; a pose outside the workspace is refused before any daemon is asked.
# A recorder CSV replays: its fault is found by name. (system.view drives the page in chromium.)
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source directory}
view=$BUILD/tools/bytewrist-view
[ -x "$view" ] || { echo "view_server: no $view (configured with -DBYTEWRIST_VIEW=OFF?)"; exit 0; }
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "view_server: FAIL: $*" >&2; exit 1; }

source "$(dirname "$0")/expect_exit.bash"
expect_exit 2 "$view" --listen nowhere
grep -q -- "--listen nowhere: give ADDR:PORT" "$tmp/err" || fail "bad --listen: $(cat "$tmp/err")"
printf 'loop:\n  rate_hz: -5\n' >"$tmp/bad.yaml"
expect_exit 78 "$view" --config "$tmp/bad.yaml"
grep -q "bad.yaml" "$tmp/err" || fail "bad config: $(cat "$tmp/err")"
printf 'a,b\n1,2\n' >"$tmp/not-recorder.csv"
expect_exit 1 "$view" --replay "$tmp/not-recorder.csv" --config "$SRC/config/bytewrist.yaml"
grep -q "not-recorder.csv: line 1 has no column t_s" "$tmp/err" || fail "bad replay: $(cat "$tmp/err")"
echo "refusals at start: $(head -c 100 "$tmp/err")"

# start NAME ARGS...: the view on a free port, its URL in $url once it serves.
start() {
  local name=$1; shift
  local port
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$view" --config "$SRC/config/bytewrist.yaml" --socket "$tmp/none.sock" \
    --listen "127.0.0.1:$port" "$@" >"$tmp/$name.log" 2>&1 &
  pids+=($!)
  url=http://127.0.0.1:$port
  for _ in $(seq 100); do
    grep -q "serving $url/" "$tmp/$name.log" && return
    sleep 0.1
  done
  fail "$name did not serve: $(cat "$tmp/$name.log")"
}

start readonly
python3 - "$url" <<'PY' || fail "the read-only view answered wrongly"
import json, sys, time, urllib.error, urllib.request
url = sys.argv[1]
def get(path, body=None, headers={}):
    req = urllib.request.Request(url + path, data=body and json.dumps(body).encode(), headers=headers)
    try:
        r = urllib.request.urlopen(req, timeout=10)
    except urllib.error.HTTPError as e:
        r = e
    return r.status, r.headers, r.read()
for path, kind in (("/", "text/html"), ("/view.js", "text/javascript"),
                   ("/three.module.min.js", "text/javascript"), ("/uPlot.iife.min.js", "text/javascript"),
                   ("/uPlot.min.css", "text/css"), ("/api/info", "application/json")):
    status, headers, body = get(path)
    assert status == 200 and headers["Content-Type"].startswith(kind), (path, status, headers)
    assert "default-src 'none'" in headers["Content-Security-Policy"], headers
    assert len(body) > 100, path
info = json.loads(get("/api/info")[2])
assert info["mode"] == "live" and info["control"] is False and info["workspace"]["radius"] == 0.7, info
for _ in range(50):
    live = json.loads(get("/api/live?since=0")[2])
    if "cannot reach the daemon at" in live["link"]["error"]:
        break
    time.sleep(0.1)
assert live["link"]["connected"] is False and live["status"] is None, live
print("no daemon:", live["link"]["error"])
status, _, body = get("/api/control", {"cmd": "enable"}, {"X-Bytewrist-Token": "x"})
assert status == 403 and "without --control" in json.loads(body)["error"], (status, body)
print("without --control:", json.loads(body)["error"])
PY

start control --control
token=$(sed -n 's/.*control token \([0-9a-f]*\) .*/\1/p' "$tmp/control.log")
[ ${#token} -eq 32 ] || fail "no 32-digit token printed: $(cat "$tmp/control.log")"
python3 - "$url" "$token" <<'PY' || fail "the controlling view answered wrongly"
import json, sys, urllib.error, urllib.request
url, token = sys.argv[1:]
def post(body, headers):
    req = urllib.request.Request(url + "/api/control", data=json.dumps(body).encode(), headers=headers)
    try:
        r = urllib.request.urlopen(req, timeout=10)
    except urllib.error.HTTPError as e:
        r = e
    return r.status, json.loads(r.read())
status, body = post({"cmd": "enable"}, {})
assert status == 403 and "token" in body["error"], (status, body)
status, body = post({"cmd": "enable"}, {"X-Bytewrist-Token": token[::-1]})
assert status == 403 and "token" in body["error"], (status, body)
status, body = post({"cmd": "set", "rpy": [0.8, 0, 0]}, {"X-Bytewrist-Token": token})
assert status == 400 and "outside the workspace" in body["error"], (status, body)
status, body = post({"cmd": "launch"}, {"X-Bytewrist-Token": token})
assert status == 400 and "unknown control command" in body["error"], (status, body)
status, body = post({"cmd": "enable"}, {"X-Bytewrist-Token": token})
assert status == 503 and "cannot reach the daemon at" in body["error"], (status, body)
print("with --control:", body["error"])
PY

# A flight-recorder dump, as the daemon writes one: its fault column names the fault.
python3 - "$tmp/dump.csv" <<'PY'
import sys
header = "t_s,state,rpy_meas_roll,rpy_meas_pitch,rpy_meas_yaw,position1,position2,position3,faults1,fault_word1,fault"
rows = ["%.3f,3,0.1,0,0,0,0,0,0,0," % (i / 500) for i in range(100)]
rows += ["%.3f,4,0.1,0,0,0,0,0,0,0,motor_silent" % (i / 500) for i in range(100, 120)]
open(sys.argv[1], "w").write(header + "\n" + "\n".join(rows) + "\n")
PY
start replay --replay "$tmp/dump.csv"
python3 - "$url" <<'PY' || fail "the replay answered wrongly"
import json, sys, urllib.request
url = sys.argv[1]
summary = json.loads(urllib.request.urlopen(url + "/api/replay", timeout=10).read())
assert summary["rows"] == 120 and summary["fault"]["name"] == "motor_silent", summary["fault"]
assert summary["fault"]["row"] == 100 and abs(summary["fault"]["t"] - 0.2) < 1e-9, summary["fault"]
row = json.loads(urllib.request.urlopen(url + "/api/replay/row?i=100", timeout=10).read())
assert row["state"] == "fault" and row["fault"] == "motor_silent", row
assert row["rpy_meas"] == [0.1, 0.0, 0.0] and row["motors"][0]["faults"] == [], row
assert abs(row["pose"]["rpy"][0]) < 1e-9, row["pose"]  # all motors at 0: home
print("replay: fault %s at row %d" % (row["fault"], row["row"]))
PY
echo "view_server: ok"
