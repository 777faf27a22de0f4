#!/usr/bin/env bash
# bytewristctl ik / fk / jacobian as the README's "Command line" describes them: JSON shapes and
# values, negative positionals, errors on stderr with a non-zero exit and nothing on stdout. Every
# call names its --config: the build tree's bytewristctl has no config of its own.
set -euo pipefail
ctl="$BUILD/tools/bytewristctl"
config="$SRC/config/bytewrist.yaml"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# check JSON_LINE PYTHON_ASSERTIONS: runs the assertions with `o` bound to the parsed object.
check() {
  python3 -c '
import json, math, sys
lines = sys.argv[1].splitlines()
assert len(lines) == 1, "expected one JSON line, got %d" % len(lines)
o = json.loads(lines[0])
def near(a, b, tol=1e-9):
    return len(a) == len(b) and all(abs(x - y) <= tol for x, y in zip(a, b))
exec(sys.argv[2])
' "$1" "$2" || fail "check failed on: $1"
}

# ik with negative positionals, a reference pose of docs/kinematics.md §8.
out=$("$ctl" ik --config "$config" --json -0.2 0.5 -0.7)
check "$out" '
assert list(o) == ["rpy", "theta", "phi", "motor", "in_workspace"], list(o)
assert near(o["rpy"], [-0.2, 0.5, -0.7])
assert near(o["theta"], [-0.7811189342, 3.1124005667, 2.0933041326])
assert near(o["phi"], [-0.2491356145, -0.4823821215, 0.7901475914])
t = o["theta"]; home = [0, 4 * math.pi / 3, 2 * math.pi / 3]
d = [t[i] - home[i] for i in range(3)]
assert near(o["motor"], [d[0], d[1] - d[0], d[2] - d[1]], 1e-12), o["motor"]
assert o["in_workspace"] is True'

# The same with --json and --config after the numbers.
out=$("$ctl" ik -0.2 0.5 -0.7 --json --config "$config")
check "$out" 'assert near(o["theta"], [-0.7811189342, 3.1124005667, 2.0933041326])'

# fk at home gives the zero pose.
out=$("$ctl" fk --config "$config" --json 0 4.1887902048 2.0943951024)
check "$out" '
assert {"theta", "rpy", "phi"} <= set(o), list(o)
assert near(o["rpy"], [0, 0, 0])
assert near(o["theta"], [0, 4.1887902048, 2.0943951024], 0)'

# fk inverts ik, negative thetas included.
out=$("$ctl" fk --config "$config" --json -- -0.7811189342496411 3.112400566730642 2.093304132606139)
check "$out" 'assert near(o["rpy"], [-0.2, 0.5, -0.7], 1e-12)'
out=$("$ctl" fk --config "$config" --json -0.7811189342496411 3.112400566730642 2.093304132606139)
check "$out" 'assert near(o["rpy"], [-0.2, 0.5, -0.7], 1e-12)'

# jacobian: two 3x3 row-major matrices; at home a pure yaw rate (all thetas equal) is yaw only.
out=$("$ctl" jacobian --config "$config" --json 0 4.1887902048 2.0943951024)
check "$out" '
for key in ("rpy_rate", "omega"):
    m = o[key]
    assert len(m) == 3 and all(len(r) == 3 for r in m), key
    assert all(math.isfinite(x) for r in m for x in r), key
J = o["rpy_rate"]
assert near([sum(J[0]), sum(J[1]), sum(J[2])], [0, 0, 1], 1e-9), J'

# A pose the linkage cannot reach: exit non-zero, a message on stderr, nothing on stdout.
if "$ctl" ik --config "$config" 0.9 0 0 >"$work/out" 2>"$work/err"; then fail "ik 0.9 0 0 succeeded"; fi
[ ! -s "$work/out" ] || fail "ik 0.9 0 0 printed on stdout: $(cat "$work/out")"
grep -q "unreachable" "$work/err" || fail "ik 0.9 0 0: no message on stderr"
if "$ctl" ik --config "$config" --json 0.9 0 0 >"$work/out" 2>"$work/err"; then fail "ik --json 0.9 0 0 succeeded"; fi
[ ! -s "$work/out" ] || fail "ik --json 0.9 0 0 printed on stdout"

# Reachable but outside the 0.7 rad tilt limit: computed and flagged.
out=$("$ctl" ik --config "$config" --json 0.6 0.4 0)
check "$out" '
assert o["in_workspace"] is False
assert all(math.isfinite(x) for x in o["theta"] + o["motor"])'

# Non-finite input is an error, never a NaN on stdout.
if "$ctl" ik --config "$config" --json nan 0 0 >"$work/out" 2>"$work/err"; then fail "ik nan succeeded"; fi
[ ! -s "$work/out" ] || fail "ik nan printed on stdout"

# Wrong number of positionals.
if "$ctl" fk --config "$config" 1 2 >"$work/out" 2>"$work/err"; then fail "fk with two numbers succeeded"; fi

# A config whose geometry breaks eq. 1 is refused, naming the relation.
sed 's/^  l2: 13.68/  l2: 15.0/' "$config" >"$work/bad.yaml"
grep -q "l2: 15.0" "$work/bad.yaml" || fail "could not build the bad config"
if "$ctl" ik --config "$work/bad.yaml" 0 0 0 >"$work/out" 2>"$work/err"; then
  fail "ik accepted a bad geometry"
fi
[ ! -s "$work/out" ] || fail "ik with a bad geometry printed on stdout"
grep -q "Rl + l2" "$work/err" || fail "bad geometry: message does not name the relation: $(cat "$work/err")"

# The human-readable default prints the same numbers.
"$ctl" ik --config "$config" -0.2 0.5 -0.7 | grep -q "^theta .*-0.7811189342, 3.1124005667, 2.0933041326" ||
  fail "human-readable ik output"

echo "kinematics verbs: all checks passed"
