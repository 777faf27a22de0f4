# Injected drive faults (over-temperature, under-voltage, over-current, encoder) and the post-set-zero
# blackout are visible on the bus the way spec §4, §7 and §10 say a real drive shows them.
source "$(dirname "$0")/common.bash"

start_emu --inject "blackout-after-zero on"
start_dump

inject "fault 1 over_temperature"
wait_for "$work/dump" ' 150001FD#0100000000000000' 5 || fail "no type-21 over-temperature report"
request 0400FD01#0000000000000000 ' 020401FD#' >/dev/null || fail "status lacks over-temperature bit 18"
request 0300FD01#0000000000000000 ' 020401FD#' >/dev/null || fail "a faulted motor enabled"
request 0400FD01#0100000000000000 ' 020001FD#' >/dev/null || fail "clear fault did not clear"
pass "over-temperature: type 21 bit 0, status bit 18, enable refused, clear-fault clears"

inject "fault 2 under_voltage"
wait_for "$work/dump" ' 150002FD#0400000000000000' 5 || fail "no type-21 under-voltage report"
request 0400FD02#0000000000000000 ' 020102FD#' >/dev/null || fail "status lacks under-voltage bit 16"
pass "under-voltage: type 21 bit 2, status bit 16"

inject "fault 3 over_current"
wait_for "$work/dump" ' 150003FD#0000010000000000' 5 || fail "no type-21 over-current report"
request 0400FD03#0000000000000000 ' 020203FD#' >/dev/null || fail "status lacks over-current bit 17"
pass "over-current: type 21 bit 16, status bit 17"

inject "fault 1 encoder"
wait_for "$work/dump" ' 150001FD#0002000000000000' 5 || fail "no type-21 encoder report"
request 0400FD01#0000000000000000 ' 020801FD#' >/dev/null || fail "status lacks encoder bit 19"
request 0400FD01#0100000000000000 ' 020001FD#' >/dev/null || fail "clear fault did not clear"
pass "encoder: type 21 bit 9, status bit 19"

# Post-set-zero blackout: reports every 10 ms, then a >= 40 ms hole about 0.55 s after the zero (the
# window is wide because the emulator may read the frame late on a loaded machine).
request 1800FD01#0102030405060100 ' 020001FD#' >/dev/null || fail "active report on not answered"
line=$(request 0600FD01#0100000000000000 ' 020001FD#') || fail "set zero not answered"
pause 1.5
request 1800FD01#0102030405060000 ' 020001FD#' >/dev/null || true
zero_at=$(grep ' 0600FD01#' "$work/dump" | tail -n 1 | sed 's/^(\([0-9.]*\)).*/\1/')
grep ' 180001FD#' "$work/dump" | sed 's/^(\([0-9.]*\)).*/\1/' >"$work/reports"
awk -v z="$zero_at" '
  $1 > z { if (prev > z && $1 - prev >= 0.040 && prev - z >= 0.40 && prev - z <= 1.00) found = 1; prev = $1 }
  END { exit !found }' "$work/reports" || fail "no >= 40 ms report gap 0.4-1.0 s after the set-zero"
pass "blackout after set-zero: the reports stop for >= 40 ms about 0.5 s later"
