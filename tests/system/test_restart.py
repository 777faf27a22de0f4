"""Drives that restart, and the setup every enable writes: a drive power-cycled mid-circle (the
emulator's `power_cycle`: back in reset, canTimeout 0, its zero moved unless the config says it is
stored) latches motor_restarted naming it; after clear_fault an enable refuses over a zero that is
not stored, and where the zero is stored (a drive restarted while holding a pose) it writes the
drive's canTimeout again and reads it back before the first operation frame; the torque limit is written and read back at every enable."""

import math
import time

import pytest

import bytewrist_kit as kit

RADIUS = 0.4
PERIOD = 2.0
# The restart is seen within the damping after the reset reply (0.1 s) and a probe (every 10
# cycles): well inside this, host stalls included.
RESTART_WITHIN = 2.0


def circle(w):
    """The wrist on a circle, at speed."""
    def point(t):
        phase = 2 * math.pi * t / PERIOD
        return (RADIUS * math.cos(phase), RADIUS * math.sin(phase), 0.0)
    w.move_to(*point(0.0))
    points = [(k / 100.0, point(k / 100.0)) for k in range(15 * 100 + 1)]
    w.client.trajectory(points, t0=time.monotonic() + 0.2)
    w.wait_status(lambda s: s["trajectory"] and s["trajectory"]["started"], "the circle")
    time.sleep(0.5)


def motors_with(c, **keys):
    return [dict(m, **keys) for m in c.data["motors"]]


def power_cycle(w, motor, moving=True):
    """Power-cycles `motor` mid-circle (or holding a tilt: then it stands where it was known);
    the status once motor_restarted names it."""
    if moving:
        circle(w)
    else:
        w.move_to(0.3, 0.2, 0.0)
    # The restart's first signs latch before the read-back names it (only from here on: a host
    # stall's fault before it is the kit's to clear).
    w.expect_faults = ("motor_restarted", "left_run_mode", "position_ambiguous")
    started = time.monotonic()
    w.emulator.inject("power_cycle %d" % motor)
    s = w.wait_status(lambda s: (s["fault"] or "").startswith("motor_restarted"),
                      "motor_restarted", timeout=10)
    took = time.monotonic() - started
    print("motor_restarted %.3f s after the power cycle" % took)
    assert s["fault"].startswith("motor_restarted: motor %d (id %d): it came back from a power "
                                 "cycle or reset" % (motor, motor)), s["fault"]
    assert took <= RESTART_WITHIN, took
    return s


def clear(w):
    def cleared():
        try:
            return w.client.clear_fault() or True
        except kit.bytewrist_client.RequestRefused:
            return False
    kit.wait_until(cleared, "clear_fault to be accepted")


def setup_before_operation(frames, motor, param, value):
    """The daemon's write of `param` to `motor` and the drive's read-back showing `value`, both
    before the daemon's first operation frame to it; returns (write, read-back) frames."""
    write = reply = None
    for f in frames:
        if f.get("motor") != motor:
            continue
        if f["type"] == 1 and kit.from_daemon(f):
            break
        if f.get("name") == "write_param" and f.get("param") == param:
            write, reply = f, None
        elif f.get("name") == "read_param_reply" and f.get("param") == param and write:
            reply = f
    assert write is not None, "no %s write to motor %d before its first operation frame" % (
        param, motor)
    assert write["value"] == pytest.approx(value), write
    assert reply is not None, "no %s read-back from motor %d before its first operation frame" % (
        param, motor)
    assert reply["ok"] and reply["value"] == pytest.approx(value), reply
    return write, reply


def test_a_drive_power_cycled_mid_circle_latches_motor_restarted_and_its_unstored_zero_refuses(
        config, wrist):
    c = config()  # zero_stored: false, the shipped default
    w = wrist(c)
    power_cycle(w, 2)
    clear(w)
    with pytest.raises(kit.bytewrist_client.RequestRefused) as refused:
        w.client.enable()
    assert "motor_restarted: motor 2 (id 2): it came back from a power cycle or reset and its " \
        "zero is not stored" in str(refused.value), str(refused.value)
    assert "re-home it with the commissioning verbs" in str(refused.value)
    assert w.status()["state"] == "ready"


def test_after_a_restart_with_a_stored_zero_clear_and_enable_write_the_watchdog_again(
        config, bus, wrist):
    c = config(motors=motors_with(config(), zero_stored=True))
    ticks = round(c.data["timeouts"]["motor_can_timeout"] / 50e-6)
    w = wrist(c)
    power_cycle(w, 2, moving=False)  # its zero survived, and it stands where it was known
    clear(w)
    mark = bus.mark()
    w.enable()
    frames = bus.caught_up().frames(mark)
    setup_before_operation(frames, 2, "canTimeout", ticks)


def test_every_enable_writes_and_reads_back_the_torque_limit(config, bus, wrist):
    c = config(motors=motors_with(config(), limit_torque=4.0))
    w = wrist(c, enable=False)
    mark = bus.mark()
    w.enable()
    frames = bus.caught_up().frames(mark)
    for motor in (1, 2, 3):
        setup_before_operation(frames, motor, "limit_torque", 4.0)
        setup_before_operation(frames, motor, "run_mode", 0)
