#!/usr/bin/env bash
# Start-up with all three motors: each is found (type 0), asked for its run_mode (type 17), stopped
# (type 4), put in operation control (run_mode = 0) and given its canTimeout (0x7028), in that
# order; the daemon reaches ready with every motor in reset and answers status; SIGTERM exits 0.
source "$(dirname "$0")/lib/common.bash"

write_config
start_wrist --inject 'position 1 0.1'

[ "$(status_field '[m["mode"] for m in s["motors"]]')" = "['reset', 'reset', 'reset']" ] ||
  fail "not every motor is in reset while ready"
[ "$(status_field '[m["id"] for m in s["motors"]]')" = "[1, 2, 3]" ] || fail "wrong motor IDs"
[ "$(status_field 's["fault"]')" = "None" ] || fail "a fault is latched after start-up"
grep -q "measured pose rpy" "$work/daemon.log" || fail "no measured pose logged"

decoded >/dev/null
python3 - "$work/decoded.jsonl" <<'PY' || fail "the start-up sequence on the bus is wrong"
import json, sys
frames = [json.loads(l) for l in open(sys.argv[1])]
requests = [f for f in frames if f.get("host") == 253 and f["type"] in (0, 3, 4, 17, 18)
            and f.get("name") != "feedback" and not f["id"].endswith("FD")]
for motor in (1, 2, 3):
    mine = [f for f in requests if f["motor"] == motor]
    steps = []
    for f in mine:
        step = (f["type"], f.get("index"), f.get("value"))
        if step not in steps:
            steps.append(step)
    want = [(0, None, None), (17, "0x7005", None), (4, None, None), (18, "0x7028", None)]
    got = [(t, i, None) for t, i, v in steps]
    assert got[:3] == want[:3], (motor, got)
    writes = [(i, v) for t, i, v in steps if t == 18]
    assert ("0x7005", 0) in writes, (motor, writes)
    assert ("0x7028", 10000) in writes, (motor, writes)  # 0.5 s in 50 us ticks
    assert not any(t == 3 for t, _, _ in steps), "enabled without being asked"
print("start-up sequence ok")
PY

stop_daemon_cleanly
pass "start-up found all motors, set them up in order, reached ready and stopped cleanly"
