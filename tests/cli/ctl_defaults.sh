#!/usr/bin/env bash
# Where bytewristctl looks without --config or --socket, run as ROOT/usr/bin/bytewristctl (the
# package's layout) from a directory outside the checkout: offline verbs read
# ROOT/etc/bytewrist/example.yaml; the socket is --socket, else --wrist's, else --config's ipc.socket, else
# $BYTEWRIST_SOCKET, else the example's ipc.socket, else /run/bytewrist/bytewrist.sock. The build
# tree's bytewristctl reads no config of the checkout: its default is /etc/bytewrist/example.yaml,
# else the example its build made (BUILD/example.yaml), so that it works with nothing installed.
# Without any example, the offline verbs exit 78 naming every path they tried.
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:?SRC must name the source directory}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "ctl_defaults: FAIL: $*" >&2; exit 1; }
unset BYTEWRIST_SOCKET

root=$tmp/root
mkdir -p "$root/usr/bin" "$root/etc/bytewrist" "$tmp/cwd"
cp "$BUILD/tools/bytewristctl" "$root/usr/bin/"
sed "s|^  socket: .*|  socket: $tmp/example.sock|" "$SRC/config/bytewrist.yaml" > "$root/etc/bytewrist/example.yaml"
grep -q "socket: $tmp/example.sock" "$root/etc/bytewrist/example.yaml" || fail "could not set the example's ipc.socket"
sed "s|^  socket: .*|  socket: $tmp/given.sock|" "$SRC/config/bytewrist.yaml" > "$tmp/given.yaml"
ctl=$root/usr/bin/bytewristctl
cd "$tmp/cwd"

source "$(dirname "$0")/expect_exit.bash"
# expect_unreachable SOCKET CMD...: CMD fails with exit 3, naming SOCKET.
expect_unreachable() {
  local socket=$1; shift
  expect_exit 3 "$@"
  grep -q "cannot reach the daemon at $socket:" "$tmp/err" || fail "$* does not name $socket: $(cat "$tmp/err")"
}

expect_exit 0 "$ctl" ik --json 0 0.3 0
grep -q '^{"rpy":\[0.0,0.3,0.0\],"theta":\[' "$tmp/out" || fail "ik from the example config: $(cat "$tmp/out")"
echo "ROOT/usr/bin/bytewristctl ik: reads ROOT/etc/bytewrist/example.yaml"

expect_unreachable "$tmp/example.sock" "$ctl" status
BYTEWRIST_SOCKET=$tmp/env.sock expect_unreachable "$tmp/env.sock" "$ctl" status
BYTEWRIST_SOCKET=$tmp/env.sock expect_unreachable "$tmp/option.sock" "$ctl" status --socket "$tmp/option.sock"
BYTEWRIST_SOCKET=$tmp/env.sock expect_unreachable "$tmp/given.sock" "$ctl" status --config "$tmp/given.yaml"
echo "status: --socket, else --config's ipc.socket, else \$BYTEWRIST_SOCKET, else the example's ipc.socket"
BYTEWRIST_SOCKET=$tmp/env.sock expect_unreachable /run/bytewrist/left.sock "$ctl" status --wrist left
expect_unreachable /run/bytewrist/left.sock "$ctl" --wrist left status
expect_exit 1 "$ctl" status --wrist ../left
echo "status --wrist left: the service instance's /run/bytewrist/left.sock, before or after the verb"

rm "$root/etc/bytewrist/example.yaml"
expect_unreachable /run/bytewrist/bytewrist.sock "$ctl" status
expect_exit 78 "$ctl" ik 0 0.3 0
grep -q "no example configuration found (tried $root/etc/bytewrist/example.yaml): give --config FILE" \
  "$tmp/err" || fail "ik without an example config: $(cat "$tmp/err")"
echo "without the example: status names /run/bytewrist/bytewrist.sock, ik names the path it tried"

# The build tree's bytewristctl: the installed example, else its build's, never the checkout's.
[[ -f "$BUILD/example.yaml" ]] || fail "the build made no $BUILD/example.yaml"
if [[ -e /etc/bytewrist/example.yaml ]]; then
  expect_exit 0 "$BUILD/tools/bytewristctl" ik 0 0.3 0
  echo "build tree: ik read the installed /etc/bytewrist/example.yaml"
fi
# without_installed CMD...: CMD where /etc/bytewrist holds nothing (a mount namespace of its own
# with an empty folder over it, when this host has an example installed).
without_installed() {
  if [[ -e /etc/bytewrist/example.yaml ]]; then
    mkdir -p "$tmp/empty"
    unshare --mount bash -c 'mount --bind "$0" /etc/bytewrist && exec "$@"' "$tmp/empty" "$@"
  else
    "$@"
  fi
}
if [[ -e /etc/bytewrist/example.yaml ]] && ! unshare --mount true 2> /dev/null; then
  echo "build tree without an installed example: not checked (no mount namespace for $(id -un))"
  exit 0
fi
expect_exit 0 without_installed "$BUILD/tools/bytewristctl" ik --json 0 0.3 0
grep -q '^{"rpy":\[0.0,0.3,0.0\],"theta":\[' "$tmp/out" || fail "build tree ik: $(cat "$tmp/out")"
echo "build tree, nothing installed: ik read $BUILD/example.yaml"
# The same program copied out of its build tree has only the installed path to try.
mkdir -p "$tmp/elsewhere"
cp "$BUILD/tools/bytewristctl" "$tmp/elsewhere/"
expect_exit 78 without_installed "$tmp/elsewhere/bytewristctl" ik 0 0.3 0
grep -q "(tried /etc/bytewrist/example.yaml): give --config FILE" "$tmp/err" ||
  fail "a copy outside the build tree: $(cat "$tmp/err")"
echo "outside the build tree, nothing installed: ik exits 78 naming /etc/bytewrist/example.yaml, the one path it tried"
