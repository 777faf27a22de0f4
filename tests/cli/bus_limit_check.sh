#!/usr/bin/env bash
# tests/bus_limit_check (the system tests' check of the bus traffic against the workspace limit):
# a capture of operation-control frames along a path inside the limit passes and prints how many
# commanded poses it checked (one after every frame once each motor has a command); a path that
# crosses the limit fails naming the frame; an outside pose that lasts only between two frames of
# one cycle (the cycle ends inside) fails too; a capture without operation-control frames fails
# (the check cannot pass on nothing). It reports the largest pose step between consecutive cycles,
# and with a MAX_STEP fails on a step beyond it.
set -euo pipefail
ctl="${BUILD:?}/tools/bytewristctl"
check="${BUILD:?}/tests/bus_limit_check"
config="${SRC:?}/config/bytewrist.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# capture ROLL PITCH YAW...: candump -L lines of one operation-control frame per motor (RS05
# position range +-4pi, big-endian u16; docs/robstride-protocol.md §4-§5) per pose, from
# `bytewristctl ik`.
capture() {
  while [ "$#" -gt 0 ]; do
    "$ctl" ik --json --config "$config" -- "$1" "$2" "$3"
    shift 3
  done | python3 -c '
import json, math, sys
for n, line in enumerate(sys.stdin):
    for motor, q in enumerate(json.loads(line)["motor"], start=1):
        u = round((q + 4 * math.pi) / (8 * math.pi) * 65535)
        print("(1700000000.%06d) vcan0 01%04X%02X#%04X7FFF00000000" % (2000 * n + motor, 0x7FFF, motor, u))
'
}

# path FROM TO STEPS: poses with tilt going from FROM to TO (roll = pitch), yaw turning.
path() {
  python3 -c '
import sys
a, b, n = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
for i in range(n + 1):
    t = a + (b - a) * i / n
    print(t / 2 ** 0.5, t / 2 ** 0.5, 0.05 * i)
' "$@"
}

# shellcheck disable=SC2046  # one word per number
capture $(path 0 0.66 12) >"$tmp/inside.log"
out=$("$check" "$config" "$tmp/inside.log" 0.7) || fail "poses inside the limit were refused: $out"
# 13 poses of 3 frames; the first two frames leave motors without a command yet.
[ "$(head -1 <<<"$out")" = 37 ] || fail "expected 37 commanded poses (frames) checked, got '$out'"
# Each step: tilt 0.055 and yaw 0.05, 0.0743 rad; 12 steps between 13 cycles.
grep -qx "pose step per cycle: the largest 0.074[0-9]* rad over 12 cycles" <<<"$out" ||
  fail "the pose step per cycle is not reported as 0.074 over 12 cycles: $out"
"$check" "$config" "$tmp/inside.log" 0.7 0.075 >/dev/null || fail "steps of 0.0743 rad exceeded 0.075"
set +e
out=$("$check" "$config" "$tmp/inside.log" 0.7 0.07)
rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "a pose step of 0\.07[0-9]* rad" <<<"$out" ||
  fail "steps of 0.0743 rad passed a bound of 0.07 (exit $rc): $out"
# A stop frame between two cycles: a new start, no step across it.
{ capture 0 0 0; echo "(1700000000.003000) vcan0 0400FD01#0000000000000000"; capture 0.3 0 0; } |
  sed 's/^(1700000000\.00[0-9]*)/(1700000000.002000)/' >"$tmp/stopped.log"
out=$("$check" "$config" "$tmp/stopped.log" 0.7 0.01) || fail "a step across a stop counted: $out"

# shellcheck disable=SC2046
capture $(path 0.6 0.76 8) >"$tmp/outside.log"
set +e
out=$("$check" "$config" "$tmp/outside.log" 0.7)
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "a pose beyond the limit passed (exit $rc): $out"
grep -q "outside the limit" <<<"$out" || fail "no reason given: $out"

# One cycle commands an outside pose and, in the same burst, the inside pose again: a check after
# each cycle only would see the inside pose.
capture 0.3 0.2 0.1 0.6 0.5 0.0 0.3 0.2 0.1 | sed 's/^(1700000000\.00[0-9]*)/(1700000000.002000)/' \
  >"$tmp/between.log"
set +e
out=$("$check" "$config" "$tmp/between.log" 0.7)
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "an outside pose between two frames of a cycle passed (exit $rc): $out"

echo "(1700000000.000000) vcan0 0200FD01#8000800080000000" >"$tmp/none.log"
set +e
"$check" "$config" "$tmp/none.log" 0.7 >/dev/null
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "a capture without operation-control frames passed (exit $rc)"
echo "bus_limit_check: inside passes; outside, outside between two frames, empty, and a pose step"
echo "beyond MAX_STEP fail; no step across a stop"
