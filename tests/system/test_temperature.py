"""The daemon's own temperature limits, below the drives' own threshold: the emulator sets motor
2's winding temperature (`temperature 2 CELSIUS`, with the cooling slowed so that it stays there).
Between limits.temperature_warning and limits.temperature_fault the status flags that motor alone,
the daemon logs it once, and the wrist stays enabled; above the fault threshold but below the
drive's own (RS05: 135 degC) the daemon latches motor_overheated naming the motor, damps and stops
every motor as for any motor fault, and the drive never sets its own over_temperature bit;
clear-fault is refused until the motor is below the fault threshold. Reaction times are counted in
the daemon's own cycles on the bus, so a host stall never makes them fail."""

import re

import pytest

import bytewrist_client as bw
import bytewrist_kit as kit
from test_faults import SLACK_CYCLES, reaction_on_bus

HOT_REPLIES = 3  # control::kHotReplies: the threshold on this many replies in a row latches
DRIVES_OWN = 135.0  # the emulated RS05's over-temperature threshold (its default)


# Capture lines from the hot injection on that hold the reaction: 6 frames a cycle, the damping
# (50 cycles) and the stop, with room for the cycles a stall of this test lets pass meanwhile.
REACTION_LINES = 4000
ID = re.compile(r" ([0-9A-F]{8})#")


def drive_faults(lines):
    """The capture's type-21 fault reports and statuses (types 2, 24) with fault bits (ID bits
    16-21): the drive's own faults."""
    found = []
    for line in lines:
        m = ID.search(line)
        can_id = int(m.group(1), 16) if m else 0
        kind = can_id >> 24
        if kind == 21 or (kind in (2, 24) and (can_id >> 16) & 0x3F):
            found.append(line)
    return found


def test_a_warm_motor_is_flagged_alone_and_a_hot_one_latches_motor_overheated_before_its_drive(
        config, bus, wrist):
    c = config()
    warning = c.data["limits"]["temperature_warning"]
    fault = c.data["limits"]["temperature_fault"]
    assert warning < fault < DRIVES_OWN
    w = wrist(c, emu_args=["--cooling-time", "100000"])
    s = w.status()
    assert s["temperature_limits"] == {"warning": warning, "fault": fault}, s["temperature_limits"]
    assert [m["temperature_warning"] for m in s["motors"]] == [False] * 3
    w.move_to(0.2, -0.1, 0.3)
    w.set(-0.1, 0.25, -0.2)  # moving when the motor warms up

    warm = (warning + fault) / 2
    w.emulator.inject("temperature 2 %g" % warm)
    s = w.wait_status(lambda s: s["motors"][1]["temperature_warning"],
                      "motor 2's temperature warning in status")
    assert [m["temperature_warning"] for m in s["motors"]] == [False, True, False], s["motors"]
    assert s["fault"] is None
    w.move_to(0.1, 0.2, -0.3)  # a warm motor keeps the wrist enabled and moving
    s = w.assert_enabled()
    assert [m["temperature_warning"] for m in s["motors"]] == [False, True, False], s["motors"]
    warned = "motor 2 (id 2) at %.1f °C, at or above limits.temperature_warning %g °C" % (
        warm, warning)
    kit.wait_until(lambda: warned in w.daemon.log_text(), "the daemon's warning line")

    hot = fault + 10
    assert hot < DRIVES_OWN
    w.expect_faults = ("motor_overheated",)
    mark = bus.mark()
    w.emulator.inject("temperature 2 %g" % hot)
    s = w.wait_state("fault")
    expected = ("motor_overheated: motor 2 (id 2) at %.1f °C, at or above "
                "limits.temperature_fault %g °C" % (hot, fault))
    assert s["fault"].startswith(expected), s["fault"]
    w.wait_status(lambda s: w.stopped_motors(s) == 3, "every motor in reset")

    # On the bus, from the injection on: the first reply of motor 2 at the fault threshold, then
    # within its replies in a row the daemon's damping and stop frames to every motor, and every
    # motor's reset status. Decoded once and only that part (decoding is slow in the guest):
    # enough lines for the damping and the stop, whatever the host stalled meanwhile.
    lines = bus.caught_up().lines()
    frames = [f for f in kit.decode(lines[mark:mark + REACTION_LINES]) if f]
    sign = next((f for f in frames if kit.is_status(f) and f["motor"] == 2 and
                 f.get("temperature", 0) >= fault), None)
    assert sign is not None, "no reply of motor 2 at %g degC on the bus" % hot
    react, stops, resets = reaction_on_bus(frames, sign["t"])
    assert react is not None, "no damping or stop frame after motor 2's first hot reply"
    assert react["type"] == 1 and react["kp"] == 0, "no damping first: %s" % react
    assert all(stops.values()) and all(resets.get(m) for m in (1, 2, 3)), (stops, resets)
    cycles = kit.daemon_cycles_between(frames, sign["t"], react["t"])
    print("%s; reacted %d cycles after motor 2's first reply at %g degC" % (
        s["fault"], cycles, hot))
    # Not before its 3rd hot reply (the 2nd and 3rd answer commands sent after the 1st came).
    assert HOT_REPLIES - 1 <= cycles <= HOT_REPLIES + SLACK_CYCLES, "after %d cycles" % cycles
    # Hot, but never at the drive's own threshold: the drive set no fault of its own, on the
    # whole capture (read from the frames' IDs: decoding all of it would take the guest minutes).
    assert not drive_faults(lines), drive_faults(lines)[:1]
    assert all(m["faults"] == [] for m in w.status()["motors"])

    with pytest.raises(bw.RequestRefused) as refused:
        w.client.clear_fault()
    assert "the cause is still present: " + expected in refused.value.error, refused.value.error
    assert w.status()["state"] == "fault"

    w.emulator.inject("temperature 2 %g" % (warning - 10))  # cooled, past the hysteresis

    def cleared():
        try:
            return w.client.clear_fault()
        except bw.RequestRefused:
            return None
    kit.wait_until(cleared, "clear-fault to be accepted once motor 2 cooled")
    s = w.wait_state("ready")
    assert [m["temperature_warning"] for m in s["motors"]] == [False] * 3, s["motors"]
    kit.wait_until(lambda: "motor 2 (id 2) back at %.1f °C" % (warning - 10) in
                   w.daemon.log_text(), "the daemon's line that motor 2 cooled")
    # One line each way, however long it stayed warm or hot.
    assert w.daemon.log_text().count("at or above limits.temperature_warning") == 1
    w.expect_faults = ()
    w.enable()
    w.move_to(0.0, 0.0, 0.0)
    w.close()
    assert w.daemon.stop() == 0
