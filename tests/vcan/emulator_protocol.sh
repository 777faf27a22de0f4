# The emulator answers can-utils frames as spec §10 says a drive does, as candump sees it.
source "$(dirname "$0")/common.bash"

start_emu
start_dump

request 0000FD01#0000000000000000 '000001FE#[0-9A-F]{16}' >/dev/null || fail "no type-0 reply"
pass "device-ID request -> type 0 to 0xFE with the UID"

request 0300FD02#0000000000000000 ' 028002FD#' >/dev/null || fail "no Run status after enable"
pass "enable -> one type-2 status in Run mode"

request 0400FD02#0000000000000000 ' 020002FD#' >/dev/null || fail "no Reset status after stop"
pass "stop -> type-2 status in Reset mode"

request 1100FD01#3412000000000000 ' 110101FD#0000000000000000' >/dev/null ||
  fail "unknown index not answered with status 1 and zero payload"
pass "type 17 of an unknown index -> type 17 status 1, zero payload"

request 1100FD01#0570000000000000 ' 110001FD#0570000000000000' >/dev/null ||
  fail "run_mode not read as 0"
pass "type 17 of run_mode -> status 0, value 0"

request 1200FD01#0B70000000002040 ' 020001FD#' >/dev/null || fail "no status after a write"
request 1100FD01#0B70000000000000 ' 110001FD#0B70000000002040' >/dev/null ||
  fail "limit_torque not read back as written (2.5)"
pass "type 18 -> status; the value reads back"

request 017FFF03#7FFF7FFF00000000 ' 020003FD#' >/dev/null || fail "type 1 in reset not answered in Reset"
pass "type 1 in Reset mode -> Reset status"

no_reply 0300FD09#0000000000000000 ' [0-9A-F]{4}09(FD|FE)#' || fail "a frame to motor 9 was answered"
no_reply 001#FFFFFFFFFFFFFFFC ' [0-9A-F]{8}#' || fail "a standard (MIT) frame was answered"
pass "frames for other IDs and standard frames are ignored"

# canTimeout = 2000 (100 ms): an enabled motor left alone drops to Reset.
request 1200FD03#28700000D0070000 ' 020003FD#' >/dev/null || fail "canTimeout write not answered"
request 0300FD03#0000000000000000 ' 028003FD#' >/dev/null || fail "motor 3 not enabled"
pause 0.5
request 017FFF03#7FFF7FFF00000000 ' 020003FD#' >/dev/null || fail "motor 3 still in Run after canTimeout"
pass "canTimeout expired -> the motor is back in Reset"

# Active reports: type 24 every EPScan_time (10 ms), until switched off.
start=$(wc -l <"$work/dump")
request 1800FD01#0102030405060100 ' 020001FD#' >/dev/null || fail "active report on not answered"
pause 1
request 1800FD01#0102030405060000 ' 020001FD#' >/dev/null || fail "active report off not answered"
reports=$(tail -n +"$((start + 1))" "$work/dump" | grep -c ' 180001FD#' || true)
[ "$reports" -ge 30 ] || fail "only $reports type-24 reports in over a second"
pause 0.3
after=$(wc -l <"$work/dump")
pause 0.5
late=$(tail -n +"$((after + 1))" "$work/dump" | grep -c ' 180001FD#' || true)
[ "$late" -eq 0 ] || fail "$late reports after switching them off"
pass "active reports: $reports type-24 frames in the second they were on, none after"
