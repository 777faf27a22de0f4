# One emulator fault scenario (sourced by daemon_fault_*.sh after lib/common.bash): enable, move,
# inject the fault, expect the named fault latched, every motor stopped (a type-4 frame to each
# after the fault and each motor reporting reset), the daemon still answering status and refusing
# enable, and the flight recorder written.
# fault_scenario INJECTION EXPECTED_FAULT_SUBSTRING [REPORTING_MOTORS]
# REPORTING_MOTORS: how many motors can still report their mode (a silent one cannot; default 3).
fault_scenario() {
  local injection=$1 expected=$2 reporting=${3:-3}
  write_config
  start_wrist
  enable_wrist
  "$CTL" set --socket "$SOCK" 0.2 0.1 0.3 >/dev/null || fail "set refused"
  local before
  before=$(wc -l <"$capture_dir/bus.log")
  inject "$injection"
  wait_for_state fault 60
  fault_contains "$expected" || fail "latched '$(status_field 's["fault"]')', expected $expected"
  stopped() { [ "$(status_field 'sum(1 for m in s["motors"] if m["mode"] == "reset")')" -ge "$reporting" ]; }
  wait_for 30 "$reporting motors to report reset" stopped
  wait_for 30 "the flight recorder file" test -s "$RECORDER"
  head -1 "$RECORDER" | grep -q "rpy_cmd_roll" || fail "the flight recorder has no header"
  [ "$(wc -l <"$RECORDER")" -gt 10 ] || fail "the flight recorder holds almost nothing"
  # Every motor was sent stop frames after the fault (the silent one too: it just does not answer).
  wait_for 20 "stop frames to every motor after the fault" sh -c \
    "tail -n +$before '$capture_dir/bus.log' | '$CTL' decode --json | python3 -c 'import json,sys; m={json.loads(l).get(\"motor\") for l in sys.stdin if json.loads(l).get(\"type\")==4}; sys.exit(0 if {1,2,3} <= m else 1)'"
  if "$CTL" enable --socket "$SOCK" >/dev/null 2>&1; then fail "enable accepted with a fault latched"; fi
  state_is fault || fail "the daemon left fault without clear_fault"
  local checked
  checked=$(check_type1_inside_limit 0.7)
  if [ "$reporting" -eq 3 ]; then
    stop_daemon_cleanly
  else
    stop_daemon
    # A motor that cannot answer cannot confirm its stop: the daemon says so and exits non-zero.
    [ "$daemon_status" -ne 0 ] || fail "bytewristd claimed a clean stop with a silent motor"
    grep -q "no reset status confirmed the stop of" "$work/daemon.log" || fail "no unconfirmed-stop message"
  fi
  pass "'$injection' latched $(grep -o 'fault latched: [^;]*' "$work/daemon.log" | head -1); motors stopped; recorder written; $checked commanded poses inside the limit"
}
