# Helpers of the fault and bad-input suites (tests/vcan/fault_*.sh, tests/vcan/badinput_*.sh),
# sourced after lib/common.bash. They measure what issue 6 asks for: when a fault was injected (the
# emulator's log), what the daemon did on the bus and how many loop cycles later (candump
# timestamps), whether the loop kept cycling (status), and whether anything commanded left the
# workspace limit (check_type1_inside_limit). Each test prints a "SAFETY:" line with its numbers;
# docs/SAFETY.md quotes them. Timing inside user-mode Linux is functional, not representative: the
# bounds below are generous and only catch a reaction that did not happen in time at all.
# The system interpreter directly where there is one: a version manager's shim (pyenv) costs
# several process starts per call, and process start-up is what is slow inside user-mode Linux.
# (As a function it also serves the python3 calls of lib/common.bash.)
if [ -x /usr/bin/python3 ]; then python3() { /usr/bin/python3 "$@"; }; fi
TIMELINE=$SRC/tests/vcan/lib/bus_timeline.py
CLIENTS=$SRC/tests/vcan/lib/ipc_clients.py

# The loop period of the test config (write_config sets 50 Hz).
period_s() { status_field '1.0 / s["loop"]["rate_hz"]'; }

# enable_and_move ROLL PITCH YAW: enable, set a pose inside the workspace, wait until it is reached.
enable_and_move() {
  "$CTL" enable --socket "$SOCK" >/dev/null || fail "enable was refused"
  wait_for_state_fast enabled 30
  move_to "$@"
}

# Yaw is compared modulo a turn: a yaw setpoint is an orientation, reached the short way round, and
# the measured yaw counts the turns made (after setpoints that turned the wrist round, yaw 0 can be
# reached at -2 pi).
move_to() {
  "$CTL" set --socket "$SOCK" "$1" "$2" "$3" >/dev/null || fail "set $* refused"
  until_status "max(abs(__import__('math').remainder(a - b, 2 * __import__('math').pi) if i == 2 else a - b) for i, (a, b) in enumerate(zip(s['rpy_meas'], [$1, $2, $3]))) < 0.03" 60 \
    "the wrist to reach $*"
}

# until_status EXPR SECONDS WHAT: polls status (one client, one connection) until EXPR over `s`.
until_status() {
  python3 "$CLIENTS" until "$SOCK" "$1" "$2" >"$work/until.txt" 2>&1 ||
    fail "timed out after ${2}s waiting for $3: $(cat "$work/until.txt")"
}

wait_for_state_fast() { until_status "s['state'] == '$1'" "${2:-30}" "state $1"; }

# loop_mark: remembers the loop's cycle and overrun counts (for loop_kept_cycling).
loop_mark() {
  read -r mark_cycles mark_overruns <<<"$(status_field 's["loop"]["cycles"], s["loop"]["overruns"]' |
    tr -d '(),')"
}

# loop_kept_cycling WHAT: the cycle count advanced since loop_mark, and overruns grew by at most
# a few (5 + 5 % of the cycles: the host is shared; this catches a stalled loop, not jitter).
# Sets `ran` and `late`: the cycles and overruns of the interval.
loop_kept_cycling() {
  local cycles overruns
  read -r cycles overruns <<<"$(status_field 's["loop"]["cycles"], s["loop"]["overruns"]' | tr -d '(),')"
  ran=$((cycles - mark_cycles))
  late=$((overruns - mark_overruns))
  [ "$ran" -gt 0 ] || fail "the loop did not cycle during $1"
  [ "$late" -le $((5 + ran / 20)) ] || fail "$late overruns in $ran cycles during $1"
}

# reaction INJECTION [MOTOR]: the daemon's reaction to INJECTION, measured on the bus, as JSON in
# $work/reaction.json (see bus_timeline.py reaction); `reaction_field EXPR` reads it.
reaction() {
  decoded >/dev/null
  python3 "$TIMELINE" reaction "$work/bus.log" "$work/decoded.jsonl" "$work/emu.log" "$1" \
    "$(period_s)" ${2:+"$2"} >"$work/reaction.json" || fail "the bus timeline could not be read"
  reaction_field 'r["reacted"]' | grep -q True || fail "no damping or stop frame after '$1'"
}

reaction_field() {
  python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print($1)" "$work/reaction.json"
}

# within_cycles EXPR BOUND WHAT: the measured EXPR (cycles) exists and is at most BOUND.
within_cycles() {
  local value
  value=$(reaction_field "$1")
  [ "$value" != None ] || fail "$3: not measured"
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) else 1)" \
    "$value" "$2" || fail "$3 after $value cycles (bound $2)"
  echo "$value"
}

# wait_for_stopped N: N motors report reset in status.
wait_for_stopped() {
  until_status "sum(1 for m in s['motors'] if m['mode'] == 'reset') >= $1" 30 "$1 motors to report reset"
}

# stays_enabled SECONDS: the daemon stays enabled, without a fault, for SECONDS.
stays_enabled() {
  python3 "$CLIENTS" during "$SOCK" "s['state'] == 'enabled'" "$1" >"$work/during.txt" 2>&1 ||
    fail "left enabled: $(cat "$work/during.txt")"
}

# safety_line TEXT: the line docs/SAFETY.md is built from.
safety_line() { echo "SAFETY: $test_name: $*"; }

# write_scenario_config [SED-EXPRESSION...]: lib/common.bash's test config, pinned to the timing
# the bounds of these tests are stated in: 50 Hz, feedback timeout 1 s (50 cycles); the loop at
# SCHED_FIFO 50 as shipped (below the emulated drives' 90), so that the test's own clients and
# tools (python3, cangen, candump on the guest's one CPU) cannot starve it: these tests state how
# the loop kept its rate.
write_scenario_config() {
  write_config 's|^\(  rate_hz:\) [0-9.]*|\1 50|' 's|^\(  feedback:\) [0-9.]*|\1 1.0|' \
    's|^\(  rt_priority:\) [0-9]*|\1 50|' "$@"
}

# fault_bits_case KIND MOTOR NAMES: one drive fault of KIND (bytewrist-emu `fault MOTOR KIND`)
# raised while the wrist moves. The daemon must latch motor_fault_bits for that motor, name the
# fault (NAMES: an extended regex of its status-bit or fault-word names), react within a few
# cycles of the fault reaching the bus (damping, then stop frames to all three), and leave every
# motor in reset. Clear-fault is refused while the drive still has the fault (under-voltage is a
# condition that stays until the emulator's `clear`); after that, clear-fault and enable bring the
# wrist back. Nothing commanded leaves the workspace limit.
fault_bits_case() {
  local kind=$1 motor=$2 names=$3
  write_scenario_config
  start_wrist
  local period
  period=$(period_s)
  enable_and_move 0.2 -0.1 0.3
  "$CTL" set --socket "$SOCK" -0.1 0.25 -0.2 >/dev/null || fail "set refused" # moving again
  local injection="fault $motor $kind"
  inject "$injection"
  wait_for_state_fast fault 30
  local reason
  reason=$(status_field 's["fault"]')
  echo "$reason" | grep -q "motor_fault_bits: motor $motor (id $motor)" || fail "$kind: latched '$reason'"
  wait_for_stopped 3
  reaction "$injection" "$motor"
  local on_bus react stops resets
  on_bus=$(within_cycles 'r["fault_on_bus_cycles"]' 5 "$kind: the fault on the bus")
  react=$(within_cycles 'r["reaction_after_fault_on_bus_cycles"]' 10 "$kind: the reaction")
  stops=$(within_cycles 'max(r["stop_cycles"].values())' 30 "$kind: stop frames to every motor")
  resets=$(within_cycles 'max(r["reset_cycles"].values())' 40 "$kind: every motor in reset")
  safety_line "fault=$kind motor=$motor latched='$reason' fault_on_bus=${on_bus}cy reaction=$(reaction_field 'r["reaction"]') after ${react}cy stops_by=${stops}cy all_reset_by=${resets}cy (period ${period}s)"
  if [ "$kind" = under_voltage ]; then
    if "$CTL" clear-fault --socket "$SOCK" >/dev/null 2>"$work/refusal.txt"; then
      fail "clear-fault accepted while motor $motor is still under-voltage"
    fi
    grep -q "still present" "$work/refusal.txt" || fail "the refusal does not say why: $(cat "$work/refusal.txt")"
    inject "clear $motor"
  fi
  cleared() { "$CTL" clear-fault --socket "$SOCK" >/dev/null 2>&1; }
  wait_for 30 "clear-fault to be accepted after $kind" cleared
  wait_for_state_fast ready 20
  enable_and_move 0.0 0.0 0.0
  local checked
  checked=$(check_type1_inside_limit 0.7)
  echo "$reason" | grep -Eq "$names" || fail "the latched reason '$reason' does not name the $kind fault ($names)"
  stop_daemon_cleanly
  pass "$kind on motor $motor latched as '$reason', reaction after $react cycles; cleared and re-enabled; $checked commanded poses inside the limit"
}

