#!/usr/bin/env bash
# check-config: the shipped config passes (exit 0, "FILE: ok"); a bad one fails with EX_CONFIG (78)
# and names the offending key on stderr; --json reports the same as one object.
set -euo pipefail
ctl="${BUILD:?}/tools/bytewristctl"
shipped="${SRC:?}/config/bytewrist.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

out=$("$ctl" check-config "$shipped") || fail "shipped config rejected (exit $?)"
[[ "$out" == "$shipped: ok" ]] || fail "unexpected output for the shipped config: $out"

out=$("$ctl" check-config --json "$shipped")
[[ "$out" == *'"ok":true'* ]] || fail "JSON for the shipped config lacks ok:true: $out"

sed 's/kp: 20.0, kd: 0.4}/kp: 900.0, kd: 0.4}/' "$shipped" > "$tmp/gain.yaml"
set +e
"$ctl" check-config "$tmp/gain.yaml" > "$tmp/out" 2> "$tmp/err"
rc=$?
set -e
[[ $rc -eq 78 ]] || fail "a Kp beyond the model range gave exit $rc, not 78"
grep -q 'motors\[0\].kp: must be in \[0, 500\]' "$tmp/err" || fail "stderr does not name the key: $(cat "$tmp/err")"
[[ ! -s "$tmp/out" ]] || fail "text mode printed on stdout for a bad config: $(cat "$tmp/out")"

printf 'motors:\n  - {id: 1}\n  - {id: 2}\n  - {id: 3}\nloops: {}\n' > "$tmp/unknown.yaml"
set +e
json=$("$ctl" check-config --json "$tmp/unknown.yaml" 2> /dev/null)
rc=$?
set -e
[[ $rc -eq 78 ]] || fail "an unknown key gave exit $rc, not 78"
[[ "$json" == *'"key":"loops"'* && "$json" == *'"ok":false'* ]] || fail "JSON error lacks the key: $json"

set +e
"$ctl" check-config "$tmp/missing.yaml" 2> /dev/null
rc=$?
set -e
[[ $rc -eq 78 ]] || fail "a missing file gave exit $rc, not 78"
echo "config_check: ok"
