#!/usr/bin/env bash
# Start-up with one motor missing (the emulator has IDs 1, 2, 5; the daemon wants 1, 2, 3): the
# daemon refuses with a clear error naming motor 3, exits non-zero, never opens its socket and never
# sends an enable frame.
source "$(dirname "$0")/lib/common.bash"

write_config
OUT=$work/emu.yaml write_config 's|{id: 3, |{id: 5, |'
EMU_CONFIG=$work/emu.yaml
start_emu
start_candump
start_daemon
status=0
wait "$daemon_pid" || status=$?
daemon_pid=
[ "$status" -ne 0 ] || fail "bytewristd started without motor 3"
grep -q "motor 3 (id 3) did not answer the device-ID request" "$work/daemon.log" ||
  fail "the error does not name the missing motor"
[ ! -e "$SOCK" ] || fail "the socket exists although start-up failed"
decoded >/dev/null
[ -z "$(frames_of 3)" ] || fail "an enable frame was sent"
pass "refused with: $(grep -o 'start-up refused: .*' "$work/daemon.log")"
