#!/usr/bin/env bash
# The Python client driving the real daemon: bytewrist-emu and bytewristd on vcan0 (this script runs
# inside tools/vcan-run; the shared helpers of tests/vcan/lib size the config for a slow guest), then
# tests/python/test_client_real_daemon.py: ready, enable, set, the measured pose converging,
# subscribe, a clamped setpoint, a refusal, disable. The daemon must exit 0 on SIGTERM.
source "$(dirname "$0")/lib/common.bash"

write_config
start_emu
start_daemon_ready
SRC=$SRC PYTHONDONTWRITEBYTECODE=1 python3 "$SRC/tests/python/test_client_real_daemon.py" "$SOCK" ||
  fail "the Python client's tests against the daemon failed"
stop_daemon
[ "$daemon_status" -eq 0 ] || fail "bytewristd exited with $daemon_status on SIGTERM"
pass "the Python client drove the daemon; it stopped cleanly"
