#!/usr/bin/env bash
# Setpoints beyond the limit, NaN, inf, huge numbers and bad JSON: the daemon clamps or refuses and
# says which in each reply, keeps running, and every operation-control frame on the bus commands a
# pose inside the workspace limit (checked from the captured traffic: decode, inverse actuation
# map, FK), not from the daemon's own word.
source "$(dirname "$0")/lib/common.bash"

write_config
start_wrist
enable_wrist

python3 - "$SOCK" <<'PY' || fail "a reply was not the expected clamp or refusal"
import json, socket, sys
sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
sock.connect(sys.argv[1])
stream = sock.makefile("rwb")
def ask(line):
    stream.write(line.encode() + b"\n")
    stream.flush()
    return json.loads(stream.readline())
cases = [
    ('{"cmd":"set","rpy":[2.0,2.0,0.0]}', "clamped"),
    ('{"cmd":"set","rpy":[0.0,-5.0,1.0]}', "clamped"),
    ('{"cmd":"set","rpy":[NaN,0,0]}', "refused"),
    ('{"cmd":"set","rpy":[Infinity,0,0]}', "refused"),
    ('{"cmd":"set","rpy":[1e400,0,0]}', "refused"),
    ('{"cmd":"set","rpy":[1e300,-1e300,0]}', "refused"),
    ('{"cmd":"set","rpy":[0.1]}', "refused"),
    ('{"cmd":"set","rpy":"up"}', "refused"),
    ('this is not json', "refused"),
    ('{"cmd":"fly"}', "refused"),
    ('{"cmd":"set","rpy":[0.69,0.0,0.0]}', "clamped"),
]
for line, expected in cases:
    reply = ask(line)
    if expected == "clamped":
        assert reply["ok"] and reply["clamped"] is True, (line, reply)
        r = reply["rpy"]
        assert r[0] ** 2 + r[1] ** 2 <= 0.68 ** 2 + 1e-9, (line, reply)
    else:
        assert not reply["ok"] and reply.get("error"), (line, reply)
    print(f"{expected:8} {line} -> {json.dumps(reply)[:100]}")
PY
# The last setpoint (clamped onto the limit) is reached and held.
wait_for 60 "the wrist to reach the clamped setpoint" sh -c \
  "'$CTL' status --socket '$SOCK' --json | python3 -c 'import json,sys; s=json.load(sys.stdin); r=s[\"rpy_meas\"]; sys.exit(0 if abs((r[0]**2+r[1]**2)**0.5-0.68)<0.02 else 1)'"
state_is enabled || fail "the daemon left the enabled state"
checked=$(check_type1_inside_limit 0.7)
stop_daemon_cleanly
pass "every reply clamped or refused as expected; $checked distinct commanded poses on the bus all inside the limit"
