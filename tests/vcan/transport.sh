# The SocketCAN transport on a real vcan bus: error frames become bus state, an interface taken
# down and brought up again is reported, data frames arrive, counters count.
source "$(dirname "$0")/common.bash"

"$PROBE" "$IFACE" 240 >"$work/probe" &
started+=($!)
probe=$!
wait_for "$work/probe" '^ready$' || fail "can_probe did not start"

# Error frames (CAN_ERR_FLAG set, linux/can/error.h), as a controller driver would deliver them.
cansend "$IFACE" 20000004#0020000000000000  # CAN_ERR_CRTL, TX passive
wait_for "$work/probe" '^state passive$' 5 || fail "passive not reported: $(cat "$work/probe")"
pass "controller error frame -> passive"
cansend "$IFACE" 20000040#0000000000000000  # CAN_ERR_BUSOFF
wait_for "$work/probe" '^state bus_off$' 5 || fail "bus_off not reported"
pass "bus-off error frame -> bus_off"
cansend "$IFACE" 20000100#0000000000000000  # CAN_ERR_RESTARTED
wait_for "$work/probe" '^state restarted$' 5 || fail "restart not reported"
pass "restarted error frame -> restarted"

cansend "$IFACE" 0300FD01#0102030405060708
wait_for "$work/probe" '^frame 0300FD01#0102030405060708$' 5 || fail "data frame not received"
pass "data frame received intact"

ip link set dev "$IFACE" down
wait_for "$work/probe" '^state down$' 5 || fail "interface down not reported"
pass "ip link set down -> down"
ip link set dev "$IFACE" up
wait_for "$work/probe" '^state active$' 5 || fail "interface up again not reported"
cansend "$IFACE" 12345679#02
wait_for "$work/probe" '^frame 12345679#02$' 5 || fail "no frame after the interface came back"
pass "ip link set up -> active, frames flow again"

kill -TERM "$probe"
wait "$probe" || fail "can_probe failed"
grep -Eq '^counters tx=0 rx=2 tx_dropped=0 error_frames=3 io_errors=1$' "$work/probe" ||
  fail "counters: $(grep counters "$work/probe")"
pass "counters: 2 frames, 3 error frames, 1 I/O error (the interface down)"
