#!/usr/bin/env bash
# bytewristctl decode (README, "Command line"): a status frame with --model RS03; the default model
# RS05 and the model per motor from --config; candump lines on stdin in both formats; a CAN frame that
# is not private protocol gives "type": null with an error and decoding goes on, and is no error for
# the exit status (exit 0), while a line that is not a CAN frame at all is (exit 1); parameter frames
# name their index and value; text mode prints one line per frame.
set -euo pipefail
ctl="${BUILD:?}/tools/bytewristctl"
shipped="${SRC:?}/config/bytewrist.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# check JSON_LINES ASSERTION...: each line parsed into objs[i]; every Python assertion must hold
# (one python3 run per output: the machine is shared and each start costs).
check() {
  local lines=$1
  shift
  python3 - "$lines" "$@" <<'PY' || fail "assertion failed for: $lines"
import json, sys
objs = [json.loads(line) for line in sys.argv[1].splitlines()]
near = lambda a, b, tol: abs(a - b) <= tol
for assertion in sys.argv[2:]:
    assert eval(assertion), (assertion, objs)
PY
}

# The status frame of docs/robstride-protocol.md §9 row 8 (RS03 ranges), with --model RS03.
out=$("$ctl" decode --json 028001FD#7E2875107D9900E6 --model RS03)
check "$out" \
  'len(objs) == 1 and objs[0]["type"] == 2 and objs[0]["name"] == "feedback"' \
  'objs[0]["mode"] == "run" and objs[0]["faults"] == []' \
  'objs[0]["motor"] == 1 and objs[0]["host"] == 0xFD and objs[0]["id"] == "0x028001FD"' \
  'near(objs[0]["position"], -0.1809, 5e-4) and near(objs[0]["velocity"], -1.709, 5e-4)' \
  'near(objs[0]["torque"], -1.125, 5e-4) and objs[0]["temperature"] == 23.0'

# Without --model the frame is read as RS05 (±50 rad/s, ±5.5 N·m), the shipped config's model.
out=$("$ctl" decode --json 028001FD#7E2875107D9900E6)
check "$out" 'objs[0]["model"] == "RS05" and near(objs[0]["velocity"], -1.709 * 50 / 20, 1e-3)'

# --config: the model of each motor ID; motor 2 is an RS03 here, motor 1 stays RS05.
sed 's/{id: 2, model: RS05,/{id: 2, model: RS03,/' \
  "$shipped" > "$tmp/mixed.yaml"
grep -q 'model: RS03' "$tmp/mixed.yaml" || fail "could not make the mixed-model config"
out=$("$ctl" decode --json --config "$tmp/mixed.yaml" 028002FD#7E2875107D9900E6 028001FD#7E2875107D9900E6)
check "$out" \
  'objs[0]["model"] == "RS03" and near(objs[0]["torque"], -1.125, 5e-4)' \
  'objs[1]["model"] == "RS05" and near(objs[1]["torque"], -1.125 * 5.5 / 60, 5e-4)'

# Operation control (docs/robstride-protocol.md §9 row 7) and parameter frames (rows 10 and 13).
out=$("$ctl" decode --json --model RS03 018AAA01#8A2E8332028F051E 1200FD01#0570000001000000 \
  11007FFD#1E7000000000F041)
check "$out" \
  'objs[0]["name"] == "operation_control" and objs[0]["host"] is None' \
  'near(objs[0]["position"], 1.0, 4e-4) and near(objs[0]["velocity"], 0.5, 7e-4)' \
  'near(objs[0]["kp"], 50, 0.08) and near(objs[0]["kd"], 2, 2e-3) and near(objs[0]["torque"], 5, 2e-3)' \
  'objs[1]["type"] == 18 and objs[1]["index"] == "0x7005" and objs[1]["param"] == "run_mode" and objs[1]["value"] == 1' \
  'objs[2]["type"] == 17 and objs[2]["param"] == "loc_kp" and objs[2]["value"] == 30.0'

# stdin: candump -L and default candump lines, a blank line, a standard (MIT) frame, garbage.
set +e
out=$(printf '%s\n' \
  '(1700000000.123456) vcan0 0300FD01#0000000000000000' \
  '' \
  '  vcan0  028001FD   [8]  7E 28 75 10 7D 99 00 E6' \
  '  vcan0  07F   [8]  FF FF FF FF FF FF FF FC' \
  'not a frame at all' \
  '(1700000000.223456) vcan0 020001FD#7FFE7F367FFF00F0' |
  "$ctl" decode --json --model RS03)
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "a line that is no CAN frame on stdin gave exit $rc, not 1"
check "$out" \
  'len(objs) == 5' \
  'objs[0]["name"] == "enable" and objs[0]["motor"] == 1 and objs[0]["host"] == 0xFD' \
  'objs[1]["mode"] == "run" and near(objs[1]["torque"], -1.125, 5e-4)' \
  'objs[2]["type"] is None and objs[2]["id"] == "0x07F" and "standard" in objs[2]["error"]' \
  'objs[3]["type"] is None and objs[3]["error"]' \
  'objs[4]["mode"] == "reset" and objs[4]["temperature"] == 24.0'

# A shared bus: another node's standard frames between the motors' are reported, not an error.
out=$(printf '%s\n' \
  '(1700000000.123456) vcan0 0300FD01#0000000000000000' \
  '(1700000000.123500) vcan0 123#DEADBEEF' \
  '  vcan0  07F   [8]  FF FF FF FF FF FF FF FC' \
  '(1700000000.223456) vcan0 020001FD#7FFE7F367FFF00F0' |
  "$ctl" decode --json --model RS03) || fail "frames of another protocol on stdin gave exit $?, not 0"
check "$out" \
  'len(objs) == 4 and objs[0]["name"] == "enable" and objs[3]["mode"] == "reset"' \
  'objs[1]["type"] is None and objs[1]["id"] == "0x123" and "standard" in objs[1]["error"]' \
  'objs[2]["type"] is None and objs[2]["id"] == "0x07F" and "standard" in objs[2]["error"]'

# As arguments the same: another protocol's frame exits 0, an argument that is no frame exits 1.
"$ctl" decode --json 123#00 0300FD01#0000000000000000 > "$tmp/out" ||
  fail "a standard frame as an argument gave exit $?, not 0"
set +e
"$ctl" decode --json 0300FD01#0000000000000000 0300FD01 > "$tmp/out"
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "an argument that is no CAN frame gave exit $rc, not 1"
check "$(cat "$tmp/out")" 'len(objs) == 2 and objs[0]["name"] == "enable" and objs[1]["type"] is None'

# Byte 7 of types 23-25 is free (the maker's sample program sends 08): the report-on request to
# motor 1 from host FD, not an active report from motor 253; the baud-rate and protocol switches.
out=$("$ctl" decode --json 1800FD01#0102030405060108 1700FD01#0102030405060208 \
  1900FD01#0102030405060208)
check "$out" \
  'objs[0]["name"] == "set_active_report" and objs[0]["motor"] == 1 and objs[0]["host"] == 0xFD' \
  'objs[1]["name"] == "set_baud_rate" and objs[1]["motor"] == 1' \
  'objs[2]["name"] == "set_protocol" and objs[2]["motor"] == 1'

# A fault in the status identifier is named.
out=$("$ctl" decode --json --model RS03 028401FD#7FFF7FFF7FFF0500)
check "$out" 'objs[0]["faults"] == ["over_temperature"] and objs[0]["temperature"] == 128.0'

# Text mode: one readable line per frame, the malformed one included (a CAN frame still: exit 0).
text=$("$ctl" decode --model RS03 0300FD7F#0000000000000000 0300FD7F#00) ||
  fail "a short RobStride frame gave exit $?, not 0"
[[ $(printf '%s\n' "$text" | wc -l) -eq 2 ]] || fail "text mode did not print two lines: $text"
[[ "$text" == *"enable"* && "$text" == *"error: data length is not 8"* ]] || fail "text mode: $text"

# An unknown model is an error before any output.
set +e
"$ctl" decode --model RS99 0300FD01#0000000000000000 > "$tmp/out" 2> "$tmp/err"
rc=$?
set -e
[[ $rc -eq 1 && ! -s "$tmp/out" ]] || fail "--model RS99 gave exit $rc with output $(cat "$tmp/out")"
grep -q 'unknown RobStride model' "$tmp/err" || fail "no message for an unknown model"
# The USB-CAN module's AT packets: the manual's worked example, recognised by its 41 54 lead.
out=$("$ctl" decode --json "41 54 90 07 e8 0c 08 05 70 00 00 01 00 00 00 0d 0a")
check "$out" \
  'len(objs) == 1 and objs[0]["type"] == 18 and objs[0]["host"] == 0xFD and objs[0]["motor"] == 1' \
  'objs[0]["param"] == "run_mode" and objs[0]["value"] == 1' \
  'objs[0]["frame"] == "1200FD01#0570000001000000"'

# A capture on stdin with --at: noise before the first packet, a packet across two lines; each frame
# decoded as usual (a "type 2" feedback, not the "type 0x14" of an ID read without the >> 3).
out=$(printf '00 ff 41
54 90 07 e8 0c 08 05 70 00 00 01 00 00 00 0d 0a
41 54 14 00 0f ec 08 7e 28 75 10 7d 99 00 e6 0d 0a
' |
  "$ctl" decode --json --at --model RS03)
check "$out" 'len(objs) == 2 and objs[0]["name"] == "write_param"' \
  'objs[1]["type"] == 2 and objs[1]["name"] == "feedback" and objs[1]["motor"] == 1' \
  'near(objs[1]["position"], -0.1809, 5e-4) and objs[1]["temperature"] == 23.0'

# Hex that holds no packet is not a capture (exit 1).
set +e
"$ctl" decode --at "00 01 02" > "$tmp/out"
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "hex without an AT packet gave exit $rc"
grep -q 'no AT packet' "$tmp/out" || fail "no message for hex without a packet: $(cat "$tmp/out")"
echo "decode_verb: ok"
