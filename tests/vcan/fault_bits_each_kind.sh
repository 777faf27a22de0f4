#!/usr/bin/env bash
# Fault bits of each kind (over-temperature, over-current, under-voltage, encoder), one after the
# other on one daemon, each raised on a different motor while the wrist is enabled and moving:
# the daemon latches motor_fault_bits naming that motor and that bit, reacts (damping, then stop
# frames to all three motors) within a few cycles of the fault reaching the bus, every motor ends
# in reset; clear-fault is refused while the drive still reports the fault, and once the cause is
# gone clear-fault and enable bring the wrist back. Nothing commanded leaves the workspace limit.
source "$(dirname "$0")/lib/common.bash"
source "$(dirname "$0")/lib/scenarios.bash"

write_scenario_config
start_emu
start_candump
start_daemon_ready
period=$(period_s)

# kind, motor, the names the latched reason may give it (its status bit, or its type-21 fault-word
# bit: robstride status_fault_names / fault_word_names)
cases=(
  "over_temperature 1 over_temperature"
  "over_current 2 over_current"
  "under_voltage 3 under_voltage"
  "encoder 1 magnetic_encoder|position_initialization"
)
misnamed=""
for entry in "${cases[@]}"; do
  read -r kind motor bit <<<"$entry"
  enable_and_move 0.2 -0.1 0.3
  "$CTL" set --socket "$SOCK" -0.1 0.25 -0.2 >/dev/null || fail "set refused"  # moving again
  injection="fault $motor $kind"
  inject "$injection"
  wait_for_state_fast fault 30
  fault_contains "motor_fault_bits: motor $motor (id $motor)" ||
    fail "$kind: latched '$(status_field 's["fault"]')'"
  # A wrong name is collected, not fatal at once, so that every kind is still measured.
  reason=$(status_field 's["fault"]')
  echo "$reason" | grep -Eq "$bit" || misnamed="$misnamed; $kind latched as '$reason'"
  wait_for_stopped 3
  reaction "$injection" "$motor"
  on_bus=$(within_cycles 'r["fault_on_bus_cycles"]' 5 "$kind: the fault on the bus")
  react=$(within_cycles 'r["reaction_after_fault_on_bus_cycles"]' 10 "$kind: the reaction")
  stops=$(reaction_field 'max(r["stop_cycles"].values())')
  within_cycles 'max(r["stop_cycles"].values())' 30 "$kind: stop frames to every motor" >/dev/null
  within_cycles 'max(r["reset_cycles"].values())' 40 "$kind: every motor in reset" >/dev/null
  resets=$(reaction_field 'max(r["reset_cycles"].values())')
  safety_line "fault=$kind motor=$motor latched='$reason' fault_on_bus=${on_bus}cy reaction=$(reaction_field 'r["reaction"]') after ${react}cy stops_by=${stops}cy all_reset_by=${resets}cy (period ${period}s)"

  # The drive still holds its fault (under-voltage is a condition: it stays until removed).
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
done

[ -z "$misnamed" ] || fail "the latched reason names the wrong fault$misnamed"
enable_and_move 0.0 0.0 0.0
decoded >/dev/null
checked=$(check_type1_inside_limit 0.7)
status=$(stop_daemon)
[ "$status" -eq 0 ] || fail "bytewristd exited $status on SIGTERM"
pass "each fault kind latched on its motor with its bit, all motors stopped, cleared and re-enabled; $checked commanded poses inside the limit"
