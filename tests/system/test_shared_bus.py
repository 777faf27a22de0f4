"""A bus shared with an arm. Three other senders at 1 kHz each (an arm's controller commanding its
own RobStride joint, that joint's replies to host 0xFD, which is this wrist's host ID too, and
parameter reads of another joint) while the wrist runs the circle: the wrist keeps running, no
fault, its share of overrun cycles within twice that of the same circle without the traffic (and
1 % of the cycles more: the shared host's own stalls), none of the traffic counted as a foreign
commander, and nothing from the wrist to a motor it does not own. And another host reading a
parameter of one of this wrist's motors: a drive answers a type-1 command to the last host that
named itself, so its status replies then go to that host; the daemon takes them."""

import re
import subprocess
import time

import bytewrist_kit as kit

# (CAN ID, what it is): types 1, 2 and 17 of the private protocol, for the arm's joints 10 and 11.
ARM = {
    0x017FFF0A: "an operation command to joint 10",
    0x02800AFD: "joint 10's status reply to host 0xFD",
    0x1100FD0B: "a parameter read of joint 11 by host 0xFD",
}
COMMANDS = (1, 3, 4, 6, 7, 17, 18)  # host-to-motor types: the motor's ID is in bits 7..0
OWNED = (1, 2, 3)
LINE = re.compile(r"^\((\d+\.\d+)\) \S+ ([0-9A-F]{8})#")


def run_circle(c):
    circle = subprocess.run([kit.CTL, "circle", "--socket", c.socket, "--period", "1",
                             "--cycles", "4", "--approach", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            timeout=60)
    assert circle.returncode == 0, "the circle failed: %s" % circle.stderr


def cansend(frame):
    subprocess.run(["cansend", kit.IFACE, frame], check=True)


def ids_on_the_bus(lines):
    ids = []
    for line in lines:
        m = LINE.match(line)
        if m:
            ids.append(int(m.group(2), 16))
    return ids


def overrun_share(before, after):
    """The overruns of the cycles between two statuses, and their share of those cycles."""
    overruns = after["loop"]["overruns"] - before["loop"]["overruns"]
    cycles = after["loop"]["cycles"] - before["loop"]["cycles"]
    return overruns, cycles, overruns / max(cycles, 1)


def test_an_arms_traffic_on_the_bus_leaves_the_circle_and_its_motors_alone(config, bus, wrist):
    c = config()
    w = wrist(c)
    before = w.status()
    run_circle(c)
    alone = overrun_share(before, w.assert_enabled())
    # Three senders at 1 kHz each, in bursts (tests/system/arm_traffic.cpp); 120 s only bounds it.
    senders = subprocess.Popen([kit.ARM_TRAFFIC, kit.IFACE, "1000", "120"] +
                               ["%08X" % can_id for can_id in ARM],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert senders.stdout.readline().strip() == "ready", senders.stderr.read()
        mark = bus.mark()
        before = w.status()
        run_circle(c)
        loaded = w.status()
    finally:
        senders.terminate()
        out, err = senders.communicate(timeout=30)
    print(out, err)
    w.assert_enabled(loaded)
    beside = overrun_share(before, loaded)
    print("overruns over the circle: %d in %d cycles alone on the bus, %d in %d beside the arm's "
          "traffic" % (alone[:2] + beside[:2]))
    # Twice as often, and 1 % of the cycles more for the host's own stalls.
    assert beside[2] <= 2 * alone[2] + 0.01, (alone, beside)
    assert loaded["bus"]["foreign_frames"] == 0, loaded["bus"]

    ids = ids_on_the_bus(bus.caught_up().lines()[mark:])
    for can_id, what in ARM.items():
        sent = ids.count(can_id)
        print("%s: %d frames" % (what, sent))
        assert sent > 1000, "the arm's traffic was not on the bus: %d of %s" % (sent, what)
    unowned = sorted({"%08X" % i for i in ids
                      if i not in ARM and i >> 24 in COMMANDS and i & 0xFF not in OWNED})
    assert not unowned, "frames to motors the wrist does not own: %s" % unowned


def test_another_hosts_parameter_reads_of_motor_2_leave_the_wrist_tracking(config, wrist):
    c = config()
    w = wrist(c)
    before = w.status()
    for _ in range(5):
        cansend("1100AA02#0570000000000000")  # host 0xAA reads motor 2's run_mode (0x7005)
        time.sleep(0.2)
    time.sleep(0.5)
    s = w.status()
    w.assert_enabled(s)
    assert s["bus"]["foreign_frames"] == before["bus"]["foreign_frames"], s["bus"]
    assert all(m["age_ms"] < 100 for m in s["motors"]), s["motors"]
    run_circle(c)
    w.assert_enabled(w.status())
