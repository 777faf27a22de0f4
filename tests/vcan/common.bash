# Shared by the vcan test scripts (sourced; not a test itself). Every process a test starts is
# recorded and killed by PID on exit; every wait is bounded.
set -euo pipefail
: "${BUILD:?BUILD must name the build directory}" "${SRC:?SRC must name the source directory}"
IFACE=${IFACE:-vcan0}
CTL=$BUILD/tools/bytewristctl
EMU=$BUILD/tools/bytewrist-emu
PROBE=$BUILD/tests/can_probe
CONFIG=$SRC/config/bytewrist.yaml
work=$(mktemp -d "${TMPDIR:-/tmp}/bytewrist-vcan.XXXXXX")
started=()
mkfifo "$work/never"
exec {never_fd}<>"$work/never"
# pause SECONDS: sleep without starting a process (process start-up is slow in user-mode Linux).
pause() { read -r -t "$1" -u "$never_fd" _ || true; }

cleanup() {
  local pid
  for pid in "${started[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${started[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  if [ -f "$work/emu.log" ]; then echo "--- emulator log (tail)" >&2; tail -n 30 "$work/emu.log" >&2; fi
  if [ -f "$work/dump" ]; then echo "--- candump (tail)" >&2; tail -n 30 "$work/dump" >&2; fi
  exit 1
}
pass() { echo "ok: $*"; }

# wait_for FILE REGEX [SECONDS]: until a line of FILE matches (default 10 s).
wait_for() {
  local file=$1 regex=$2 limit=${3:-10} waited=0
  while ! grep -Eq -- "$regex" "$file" 2>/dev/null; do
    pause 0.1
    waited=$((waited + 1))
    [ "$waited" -lt $((limit * 10)) ] || return 1
  done
}

# start_emu [ARG...]: the emulator on $IFACE with the shipped config, control FIFO at $work/control,
# logging every frame (EMU_LOG_LEVEL, default debug), at SCHED_FIFO 90: it stands in for hardware
# drives, which answer whatever the (single-CPU) guest is doing, ahead of a daemon's loop.
start_emu() {
  "$EMU" --config "$CONFIG" --iface "$IFACE" --control "$work/control" \
    --log-level "${EMU_LOG_LEVEL:-debug}" --rt-priority 90 "$@" \
    2>"$work/emu.log" &
  started+=($!)
  wait_for "$work/emu.log" "emulating .* motor" || fail "the emulator did not start"
}

# inject LINE: a run-time fault injection, applied before it returns.
inject() {
  local before
  before=$(grep -c "injected: " "$work/emu.log" || true)
  echo "$1" >"$work/control"
  local waited=0
  while [ "$(grep -c "injected: " "$work/emu.log" || true)" -le "$before" ]; do
    pause 0.1
    waited=$((waited + 1))
    [ "$waited" -lt 100 ] || fail "injection '$1' not applied"
  done
}

# start_dump: candump -L into $work/dump, returning once it demonstrably records.
start_dump() {
  candump -L "$IFACE" >"$work/dump" &
  started+=($!)
  local tries=0
  until grep -q "7FF#" "$work/dump" 2>/dev/null; do
    cansend "$IFACE" "7FF#"
    pause 0.2
    tries=$((tries + 1))
    [ "$tries" -lt 50 ] || fail "candump does not record"
  done
}

# request FRAME REGEX [SECONDS]: sends FRAME with cansend and waits for a new candump line matching
# REGEX (the reply). Prints the matching line.
request() {
  local frame=$1 regex=$2 limit=${3:-5} start
  start=$(wc -l <"$work/dump")
  cansend "$IFACE" "$frame"
  local waited=0
  until tail -n +"$((start + 1))" "$work/dump" | grep -Eq -- "$regex"; do
    pause 0.1
    waited=$((waited + 1))
    [ "$waited" -lt $((limit * 10)) ] || return 1
  done
  tail -n +"$((start + 1))" "$work/dump" | grep -E -- "$regex" | head -n 1
}

# no_reply FRAME REGEX [SECONDS]: sends FRAME; fails the test if a line matching REGEX shows up.
no_reply() {
  local frame=$1 regex=$2 limit=${3:-1} start
  start=$(wc -l <"$work/dump")
  cansend "$IFACE" "$frame"
  pause "$limit"
  ! tail -n +"$((start + 1))" "$work/dump" | grep -Eq -- "$regex"
}
