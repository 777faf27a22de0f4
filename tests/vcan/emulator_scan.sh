# bytewristctl scan finds exactly the emulator's motors (the shipped config: IDs 1, 2, 3).
source "$(dirname "$0")/common.bash"

start_emu
"$CTL" scan --iface "$IFACE" --json >"$work/scan.json" || fail "scan failed"
ids=$(python3 -c 'import json,sys; print(" ".join(str(json.loads(l)["id"]) for l in open(sys.argv[1])))' "$work/scan.json")
[ "$ids" = "1 2 3" ] || fail "scan found '$ids', expected '1 2 3'"
uids=$(python3 -c 'import json,sys; print(len({json.loads(l)["uid"] for l in open(sys.argv[1])}))' "$work/scan.json")
[ "$uids" = 3 ] || fail "the three motors do not have three distinct UIDs"
pass "scan lists motors 1, 2, 3 with distinct UIDs"

"$CTL" scan --iface "$IFACE" >"$work/scan.txt" || fail "text scan failed"
grep -q "^motor 2  uid " "$work/scan.txt" || fail "text scan lacks motor 2: $(cat "$work/scan.txt")"
pass "text scan lists motor 2"
