# Injected link faults (start position, silent, dropped and late replies, wrong protocol) are
# visible on the bus the way spec §10 says a real drive shows them.
source "$(dirname "$0")/common.bash"

start_emu --inject "position 1 0.3"
start_dump

# Start position 0.3 rad: position code (0.3 + 12.57) * 65535 / 25.14 = 33549 (manual formula).
line=$(request 0400FD01#0000000000000000 ' 020001FD#') || fail "no status from motor 1"
data=${line##*#}
code=$((16#${data:0:4}))
[ "$code" -ge 33547 ] && [ "$code" -le 33551 ] || fail "start position code $code, expected ~33549"
pass "start position 0.3 rad shows in the status (code $code)"

inject "silent 2"
no_reply 0000FD02#0000000000000000 ' 000002FE#' || fail "silent motor 2 answered"
request 0000FD01#0000000000000000 ' 000001FE#' >/dev/null || fail "motor 1 fell silent too"
inject "clear 2"
request 0000FD02#0000000000000000 ' 000002FE#' >/dev/null || fail "motor 2 silent after clear"
pass "silent: no answer at all; the others answer; clear restores"

inject "drop 3 1"
no_reply 0300FD03#0000000000000000 ' 02[0-9A-F]{2}03FD#' || fail "motor 3 answered with drop 1"
inject "clear 3"
request 0400FD03#0000000000000000 ' 020003FD#' >/dev/null || fail "motor 3 not answering after clear"
pass "drop 1: every reply lost"

inject "late 2 300ms"
line=$(request 0000FD02#0000000000000000 ' 000002FE#') || fail "late motor 2 never answered"
sent_at=$(grep ' 0000FD02#' "$work/dump" | tail -n 1 | sed 's/^(\([0-9.]*\)).*/\1/')
reply_at=$(echo "$line" | sed 's/^(\([0-9.]*\)).*/\1/')
awk -v s="$sent_at" -v r="$reply_at" 'BEGIN { exit !(r - s >= 0.3) }' ||
  fail "late reply after $(awk -v s="$sent_at" -v r="$reply_at" 'BEGIN { print r - s }') s"
inject "clear 2"
pass "late 300ms: the reply comes at least 0.3 s after the request"

inject "protocol 3 mit"
no_reply 0000FD03#0000000000000000 ' 000003FE#' || fail "motor 3 in MIT protocol answered type 0"
inject "protocol 3 private"
request 0000FD03#0000000000000000 ' 000003FE#' >/dev/null || fail "motor 3 silent back in private"
pass "wrong protocol (MIT): private-protocol frames get no answer"
