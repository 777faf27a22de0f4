# The bus verbs against the emulator: scan finds exactly its motors (the shipped config, given as
# --config for the host ID: IDs 1, 2, 3); zero refuses without a terminal and --yes, and with --yes
# sets the zero and reports the reply.
source "$(dirname "$0")/common.bash"

start_emu --inject "position 2 0.4"
"$CTL" scan --config "$CONFIG" --iface "$IFACE" --json >"$work/scan.json" || fail "scan failed"
# (No python here: its start-up under pyenv takes tens of seconds in user-mode Linux.)
ids=$(sed -n 's/.*"id":\([0-9]*\).*/\1/p' "$work/scan.json" | tr '\n' ' ' | sed 's/ $//')
[ "$ids" = "1 2 3" ] || fail "scan found '$ids', expected '1 2 3'"
uids=$(sed -n 's/.*"uid":"\([0-9A-F]*\)".*/\1/p' "$work/scan.json" | sort -u | wc -l)
[ "$uids" = 3 ] || fail "the three motors do not have three distinct UIDs"
pass "scan lists motors 1, 2, 3 with distinct UIDs"

"$CTL" scan --config "$CONFIG" --iface "$IFACE" >"$work/scan.txt" || fail "text scan failed"
grep -q "^motor 2  uid " "$work/scan.txt" || fail "text scan lacks motor 2: $(cat "$work/scan.txt")"
pass "text scan lists motor 2"

if "$CTL" zero --config "$CONFIG" --iface "$IFACE" --id 2 </dev/null 2>"$work/zero.err"; then
  fail "zero ran without a terminal and without --yes"
fi
grep -q -- "--yes" "$work/zero.err" || fail "the refusal does not mention --yes: $(cat "$work/zero.err")"
grep -q "recv 0600FD02" "$work/emu.log" && fail "a refused zero still reached the bus"
pass "zero without a terminal and without --yes: refused, nothing sent"

"$CTL" zero --config "$CONFIG" --iface "$IFACE" --id 2 --yes --json >"$work/zero.json" || fail "zero --yes failed"
reply=$(cat "$work/zero.json")
for field in '"id":2' '"zeroed":true' '"faults":\[\]' '"mode":"reset"'; do
  echo "$reply" | grep -q "$field" || fail "zero reply lacks $field: $reply"
done
position=$(echo "$reply" | sed -n 's/.*"position":\([-0-9.e]*\).*/\1/p')
awk -v p="$position" 'BEGIN { exit !(p > -0.001 && p < 0.001) }' ||
  fail "position after the zero is '$position' (was 0.4 rad)"
pass "zero --yes: motor 2 answers, its position is now 0 (was 0.4 rad)"

if "$CTL" zero --config "$CONFIG" --iface "$IFACE" --id 9 --yes --timeout 300 2>"$work/zero9.err"; then
  fail "zero of an absent motor succeeded"
fi
grep -q "motor 9 did not answer" "$work/zero9.err" || fail "absent motor: $(cat "$work/zero9.err")"
pass "zero of an absent motor: a clear error"
