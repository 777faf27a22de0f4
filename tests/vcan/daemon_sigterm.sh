#!/usr/bin/env bash
# SIGTERM while moving: the daemon ramps to hold, stops every motor (type 4), waits until each
# reports that it left run mode, and exits 0; the last frame to each motor is a stop, answered with
# a reset status.
source "$(dirname "$0")/lib/common.bash"

write_config
start_wrist
enable_wrist
"$CTL" set --socket "$SOCK" 0.0 0.0 2.5 >/dev/null || fail "set refused"
wait_for 30 "the wrist to start moving" sh -c "[ \"\$('$CTL' status --socket '$SOCK' --json | python3 -c 'import json,sys; print(abs(json.load(sys.stdin)[\"rpy_meas\"][2]) > 0.2)')\" = True ]"
stop_daemon_cleanly
grep -q "all motors stopped" "$work/daemon.log" || fail "no confirmation of the stop in the log"
decoded >/dev/null
python3 - "$work/decoded.jsonl" <<'PY' || fail "the motors were not left stopped"
import json, sys
frames = [json.loads(l) for l in open(sys.argv[1])]
for motor in (1, 2, 3):
    sent = [f for f in frames if f.get("motor") == motor and f["id"].endswith("%02X" % motor)]
    replies = [f for f in frames if f.get("motor") == motor and f["type"] == 2]
    assert sent[-1]["type"] == 4, (motor, sent[-1])
    assert replies[-1]["mode"] == "reset", (motor, replies[-1])
    assert any(f["type"] == 1 for f in sent), f"motor {motor} was never commanded"
print("last frames are stops, last replies reset")
PY
check_type1_inside_limit 0.7 >/dev/null
pass "SIGTERM mid-motion stopped every motor and exited 0"
