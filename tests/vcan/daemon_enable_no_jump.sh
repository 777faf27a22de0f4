#!/usr/bin/env bash
# Enable at a non-home measured pose: the motors start at chosen positions; after enable the first
# operation-control frames command exactly the measured positions (within the frame resolution),
# so the wrist does not jump; every motor gets its enable frame before its first type-1 frame.
source "$(dirname "$0")/lib/common.bash"

write_config
start_wrist --inject 'position 1 0.3' --inject 'position 2 -0.2' --inject 'position 3 0.25'
enable_wrist
wait_for 20 "type-1 frames on the bus" sh -c "'$CTL' decode --json < '$capture_dir/bus.log' | grep -q '\"type\":1'"
decoded >/dev/null
python3 - "$work/decoded.jsonl" <<'PY' || fail "the first commands after enable are not the measured pose"
import json, sys
frames = [json.loads(l) for l in open(sys.argv[1])]
measured = {1: 0.3, 2: -0.2, 3: 0.25}
resolution = 8 * 3.1416 / 65535 * 2  # two steps of the 16-bit position field
for motor, position in measured.items():
    mine = [f for f in frames if f.get("motor") == motor and f["type"] in (1, 3)
            and f.get("name") != "feedback"]
    first_enable = next(i for i, f in enumerate(mine) if f["type"] == 3)
    first_command = next(i for i, f in enumerate(mine) if f["type"] == 1)
    assert first_enable < first_command, f"motor {motor}: type 1 before enable"
    first = mine[first_command]
    assert abs(first["position"] - position) < resolution, (motor, first["position"], position)
    print(f"motor {motor}: first command {first['position']:.5f}, measured {position}")
PY
pass "enabled from the measured pose, no jump"
