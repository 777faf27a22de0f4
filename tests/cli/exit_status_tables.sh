#!/usr/bin/env bash
# The README's two exit-status tables ("Command line") are the code's: the codes the
# `bytewristctl exits` table lists are 0 and exactly the kExit* constants of tools/bytewristctl/,
# those of the `bytewristd exits` table exactly the kExit* constants of
# include/bytewrist/daemon/daemon.hpp; and the programs exit with them where it can be seen
# without a daemon or a bus: bad input 1, no daemon 3, a bad config 78, a bad command line 64 (the
# daemon), an interface that is not there 69.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source tree}
fail() { echo "exit_status_tables: FAIL: $*" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# table_codes TITLE: the numbers in the first column of the README table headed "| `TITLE` exits |".
table_codes() {
  awk -v head="| \`$1\` exits |" 'index($0, head) == 1 {on=1; next} on && !/^\|/ {exit}
    on && /^\| [0-9]+ \|/ {print $2}' "$SRC/README.md" | sort -n | xargs
}
# code_codes FILE...: 0 and the values of every `constexpr int kExit... = N` in FILE...
code_codes() {
  { echo 0; cat "$@" | tr -d '\n' | grep -oE 'constexpr int kExit[A-Za-z]+ *= *[0-9]+' |
    grep -oE '[0-9]+$'; } | sort -nu | xargs
}
ctl_table=$(table_codes bytewristctl)
daemon_table=$(table_codes bytewristd)
[[ -n "$ctl_table" && -n "$daemon_table" ]] || fail "README.md has no exit-status tables"
ctl_code=$(code_codes "$SRC"/tools/bytewristctl/*.hpp "$SRC"/tools/bytewristctl/*.cpp)
daemon_code=$(code_codes "$SRC/include/bytewrist/daemon/daemon.hpp")
[[ "$ctl_table" == "$ctl_code" ]] ||
  fail "README's bytewristctl exits: $ctl_table; tools/bytewristctl/ exits with: $ctl_code"
[[ "$daemon_table" == "$daemon_code" ]] ||
  fail "README's bytewristd exits: $daemon_table; daemon.hpp exits with: $daemon_code"
echo "README: bytewristctl exits $ctl_table, bytewristd exits $daemon_table, as the code"

source "$(dirname "$0")/expect_exit.bash"
# expect_exit_said CODE CMD...: expect_exit, then what it said.
expect_exit_said() {
  expect_exit "$@"
  echo "exit $1: $(head -c 150 "$tmp/err" | head -1)"
}
ctl=$BUILD/tools/bytewristctl
daemon=$BUILD/src/bytewristd
printf 'motors: [{id: 1}]\n' > "$tmp/bad.yaml"
sed "s|^  interface: .*|  interface: nosuchcan7|; s|^  wait_for_interface: .*|  wait_for_interface: 0|" \
  "$SRC/config/bytewrist.yaml" > "$tmp/absent.yaml"
grep -q "interface: nosuchcan7$" "$tmp/absent.yaml" && grep -q "wait_for_interface: 0$" "$tmp/absent.yaml" ||
  fail "could not write a config naming an absent interface"

expect_exit_said 1 "$ctl" ik --config "$SRC/config/bytewrist.yaml" 0 1.5 0
expect_exit_said 3 "$ctl" status --socket "$tmp/none.sock"
expect_exit_said 78 "$ctl" check-config "$tmp/bad.yaml"
expect_exit_said 78 "$daemon" --config "$tmp/bad.yaml"
expect_exit_said 64 "$daemon" --config "$tmp/bad.yaml" --no-such-option
expect_exit_said 69 "$daemon" --config "$tmp/absent.yaml" --socket "$tmp/d.sock"
