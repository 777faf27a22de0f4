# Shared helpers of the daemon's vcan tests (tests/vcan/daemon_*.sh). Sourced, not a test itself.
# Real processes on a real vcan bus: bytewrist-emu, bytewristd, bytewristctl, candump. Every process
# started here is stopped by its own PID; every wait polls a condition with a timeout (UML timing is
# slow and noisy: the timeouts are generous and nothing asserts a duration).
set -euo pipefail
BUILD=${BUILD:?BUILD must name the build directory}
SRC=${SRC:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)}
CTL=$BUILD/tools/bytewristctl
EMU=$BUILD/tools/bytewrist-emu
DAEMON=$BUILD/src/bytewristd
IFACE=vcan0

test_name=$(basename "$0" .sh)
work=$(mktemp -d "${TMPDIR:-/tmp}/bytewrist-$test_name.XXXXXX")
# candump writes to tmpfs: inside user-mode Linux, writes to the host file system are slow enough to
# stall the guest.
capture_dir=$(mktemp -d /dev/shm/bytewrist-$test_name.XXXXXX 2>/dev/null || mktemp -d "$work/cap.XXXX")
SOCK=$work/wrist.sock
CONFIG=$work/wrist.yaml
EMU_CONFIG=$work/wrist.yaml
EMU_CONTROL=$work/emu.control
RECORDER=$work/flight-recorder.csv
emu_pid=
daemon_pid=
candump_pid=

cleanup() {
  local status=$?
  for pid in $daemon_pid $emu_pid $candump_pid; do
    kill -TERM "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  rm -rf "$capture_dir"
  if [ "$status" -eq 0 ]; then rm -rf "$work"; else echo "$test_name: files kept in $work" >&2; fi
}
trap cleanup EXIT

fail() {
  echo "$test_name: FAIL: $*" >&2
  for log in emu daemon; do
    [ -f "$work/$log.log" ] && { echo "--- $log.log (tail)" >&2; tail -n 25 "$work/$log.log" >&2; }
  done
  exit 1
}

pass() { echo "$test_name: ok: $*"; }

# wait_for SECONDS DESCRIPTION CMD...: polls CMD every 0.1 s until it succeeds.
wait_for() {
  local seconds=$1 what=$2
  shift 2
  local tries=$((seconds * 10))
  for ((i = 0; i < tries; i++)); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.1
  done
  fail "timed out after ${seconds}s waiting for: $what"
}

# write_config [SED-EXPRESSION...]: the shipped config with timings sized for a slow, shared host,
# this test's recorder path, and any extra edits.
write_config() {
  local out=${OUT:-$CONFIG}
  local edits=(
    -e 's|^\(  rate_hz:\) [0-9.]*|\1 50|'
    -e 's|^\(  rt_priority:\) [0-9]*|\1 0|'
    -e 's|^\(  lock_memory:\) [a-z]*|\1 false|'
    -e 's|^\(  feedback:\) [0-9.]*|\1 2.0|'
    -e 's|^\(  setpoint_stale:\) [0-9.]*|\1 0.5|'
    -e 's|^\(  motor_can_timeout:\) [0-9.]*|\1 0.5|'
    -e 's|^\(  startup:\) [0-9.]*|\1 2.0|'
    -e "s|^\(  path:\) [^ ]*|\1 $RECORDER|"
  )
  for e in "$@"; do edits+=(-e "$e"); done
  sed "${edits[@]}" "$SRC/config/bytewrist.yaml" >"$out"
  "$CTL" check-config "$out" >/dev/null || fail "the test config $out is invalid"
}

# start_emu [ARGS...]: bytewrist-emu on vcan0 with a control FIFO for run-time fault injection.
# At SCHED_FIFO 90: it stands in for hardware drives, which answer whatever the (single-CPU) guest is
# doing, so it runs ahead of the daemon's loop and of the test's clients.
start_emu() {
  "$EMU" --config "$EMU_CONFIG" --iface "$IFACE" --control "$EMU_CONTROL" --rt-priority 90 "$@" \
    >"$work/emu.log" 2>&1 &
  emu_pid=$!
  wait_for 30 "bytewrist-emu to come up" grep -q "emulating .* motor" "$work/emu.log"
  # On one CPU (user-mode Linux) these tests' timing rests on it: fail loudly rather than run with
  # drives that queue behind the test's clients. (With more CPUs an unprivileged run may do without.)
  [ "$(nproc)" -gt 1 ] || chrt -p "$emu_pid" | grep -q "SCHED_FIFO" ||
    fail "bytewrist-emu is not at SCHED_FIFO on a single CPU: $(chrt -p "$emu_pid")"
}

# inject LINE: a fault injection into the running emulator.
inject() {
  echo "$1" >"$EMU_CONTROL"
  wait_for 10 "the emulator to apply '$1'" grep -qF "injected: $1" "$work/emu.log"
}

# start_candump: candump -L of the whole bus, confirmed running by a marker frame it must see.
start_candump() {
  candump -L "$IFACE" >"$capture_dir/bus.log" 2>&1 &
  candump_pid=$!
  for ((i = 0; i < 100; i++)); do
    cansend "$IFACE" 123#0000000000000000 2>/dev/null || true
    grep -q "123#0000000000000000" "$capture_dir/bus.log" && return 0
    sleep 0.1
  done
  fail "candump did not start capturing"
}

# bus_log: a copy of the capture's RobStride frames so far, at $work/bus.log: 29-bit IDs only, so
# without the start marker and other nodes' standard frames (fault_bus_flood's cangen).
bus_log() {
  grep -E ' [0-9A-F]{8}#' "$capture_dir/bus.log" >"$work/bus.log" || true
  echo "$work/bus.log"
}

# decoded: every RobStride frame captured so far, one JSON object per line ($work/decoded.jsonl).
decoded() {
  "$CTL" decode --json <"$(bus_log)" >"$work/decoded.jsonl" || fail "bytewristctl decode failed"
  echo "$work/decoded.jsonl"
}

start_daemon() {
  "$DAEMON" --config "$CONFIG" --socket "$SOCK" "$@" >"$work/daemon.log" 2>&1 &
  daemon_pid=$!
}

# status_field EXPR: a Python expression over the status object `s`, printed.
status_field() {
  "$CTL" status --socket "$SOCK" --json 2>/dev/null |
    python3 -c "import json,sys; s=json.loads(sys.stdin.readline()); print($1)"
}

state_is() { [ "$(status_field 's["state"]')" = "$1" ]; }
fault_contains() { status_field 's["fault"] or ""' | grep -q "$1"; }

wait_for_state() { wait_for "${2:-30}" "state $1" state_is "$1"; }

start_daemon_ready() {
  start_daemon "$@"
  wait_for 40 "the daemon socket" test -S "$SOCK"
  wait_for_state ready 40
}

# start_wrist [EMU-ARGS...]: the emulated drives, candump of the bus, and the daemon ready.
start_wrist() {
  start_emu "$@"
  start_candump
  start_daemon_ready
}

# enable_wrist: enable, and wait for the state enabled.
enable_wrist() {
  "$CTL" enable --socket "$SOCK" >/dev/null || fail "enable was refused"
  wait_for_state enabled 30
}

# stop_daemon: SIGTERM; its exit status in $daemon_status (not a subshell: only this shell can wait).
stop_daemon() {
  kill -TERM "$daemon_pid"
  daemon_status=0
  wait "$daemon_pid" || daemon_status=$?
  daemon_pid=
}

# stop_daemon_cleanly: stop_daemon, and fail unless the daemon exited 0 (every motor confirmed stopped).
stop_daemon_cleanly() {
  stop_daemon
  [ "$daemon_status" -eq 0 ] || fail "bytewristd exited $daemon_status on SIGTERM"
}

# frames_of TYPE [MOTOR]: decoded frames of a communication type (and motor), one JSON per line.
frames_of() {
  python3 - "$work/decoded.jsonl" "$1" "${2:-}" <<'PY'
import json, sys
path, kind, motor = sys.argv[1], int(sys.argv[2]), sys.argv[3]
for line in open(path):
    f = json.loads(line)
    if f.get("type") == kind and (motor == "" or f.get("motor") == int(motor)):
        print(json.dumps(f))
PY
}

# check_type1_inside_limit [RADIUS]: every operation-control frame captured on the bus so far, with
# the newest commanded positions of the other two motors, through the test config's actuation map
# and forward kinematics (tests/vcan/bus_limit_check.cpp), has pitch^2 + roll^2 < RADIUS^2 (default
# 0.7). Prints how many commanded poses it checked.
check_type1_inside_limit() {
  "$BUILD/tests/bus_limit_check" "$CONFIG" "$(bus_log)" "${1:-0.7}" >"$work/limit.txt" ||
    fail "a commanded pose on the bus is outside the limit: $(cat "$work/limit.txt")"
  cat "$work/limit.txt"
}
