# Sourced by the CLI tests (.bash: the tests are the *.sh of this folder).
# expect_exit CODE CMD...: runs CMD, checks its exit status; stdout and stderr in $tmp/out and
# $tmp/err. Needs the sourcing script's `fail` and `$tmp`.
expect_exit() {
  local want=$1; shift
  set +e
  "$@" > "$tmp/out" 2> "$tmp/err"
  local rc=$?
  set -e
  [[ $rc -eq $want ]] || fail "$* exited $rc, expected $want; stderr: $(cat "$tmp/err")"
}
