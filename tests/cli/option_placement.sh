#!/usr/bin/env bash
# bytewristctl's common options stand before or after the verb alike: `bytewristctl --json --config
# F ik ...` prints what `bytewristctl ik ... --json --config F` prints (an offline verb), and
# `bytewristctl --socket P status` fails as `bytewristctl status --socket P` does when nothing
# listens at P (exit 3, naming P). Before a verb that does not take it an option is refused, as it
# is after that verb.
set -euo pipefail
ctl="${BUILD:?}/tools/bytewristctl"
config="${SRC:?}/config/bytewrist.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "option_placement: FAIL: $*" >&2; exit 1; }

# run NAME CMD...: CMD's stdout, stderr and exit status in $tmp/NAME.{out,err,rc}.
run() {
  local name=$1; shift
  set +e
  "$@" > "$tmp/$name.out" 2> "$tmp/$name.err"
  echo $? > "$tmp/$name.rc"
  set -e
}

run ik_before "$ctl" --json --config "$config" ik -0.2 0.5 -0.7
run ik_after "$ctl" ik -0.2 0.5 -0.7 --json --config "$config"
[[ $(cat "$tmp/ik_before.rc") == 0 ]] || fail "options before ik: exit $(cat "$tmp/ik_before.rc"): $(cat "$tmp/ik_before.err")"
[[ $(cat "$tmp/ik_after.rc") == 0 ]] || fail "options after ik: exit $(cat "$tmp/ik_after.rc"): $(cat "$tmp/ik_after.err")"
grep -q '^{"rpy":\[-0.2,0.5,-0.7\],"theta":\[' "$tmp/ik_before.out" ||
  fail "options before ik: not the JSON answer: $(cat "$tmp/ik_before.out")"
cmp -s "$tmp/ik_before.out" "$tmp/ik_after.out" ||
  fail "ik printed differently: before '$(cat "$tmp/ik_before.out")', after '$(cat "$tmp/ik_after.out")'"
echo "ik: --json --config before and after the verb print the same JSON"

# Split: one option before the verb, one after.
run ik_split "$ctl" --config "$config" ik --json -0.2 0.5 -0.7
cmp -s "$tmp/ik_split.out" "$tmp/ik_after.out" || fail "ik with --config before, --json after: $(cat "$tmp/ik_split.err")"
echo "ik: --config before and --json after the verb: the same JSON"

nobody="$tmp/nobody.sock"
run status_before "$ctl" --socket "$nobody" status
run status_after "$ctl" status --socket "$nobody"
for placement in before after; do
  rc=$(cat "$tmp/status_$placement.rc")
  [[ $rc == 3 ]] || fail "status, --socket $placement the verb: exit $rc, not 3: $(cat "$tmp/status_$placement.err")"
  grep -q "cannot reach the daemon at $nobody" "$tmp/status_$placement.err" ||
    fail "status, --socket $placement the verb, does not name $nobody: $(cat "$tmp/status_$placement.err")"
done
cmp -s "$tmp/status_before.err" "$tmp/status_after.err" || fail "status failed differently before and after"
echo "status: --socket before and after the verb: exit 3 naming $nobody"

run json_status "$ctl" --json --socket "$nobody" status
[[ $(cat "$tmp/json_status.rc") == 3 ]] || fail "--json --socket before status: exit $(cat "$tmp/json_status.rc")"

run socket_before_ik "$ctl" --socket "$nobody" ik 0 0 0
[[ $(cat "$tmp/socket_before_ik.rc") != 0 && ! -s "$tmp/socket_before_ik.out" ]] ||
  fail "--socket before ik (which takes no --socket) was accepted"
grep -q -- "ik does not take --socket" "$tmp/socket_before_ik.err" ||
  fail "--socket before ik: $(cat "$tmp/socket_before_ik.err")"
run config_before_check "$ctl" --config "$config" check-config "$config"
[[ $(cat "$tmp/config_before_check.rc") != 0 ]] || fail "--config before check-config (which takes none) was accepted"
echo "an option before a verb that does not take it is refused, naming both"
