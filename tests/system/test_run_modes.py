"""bytewrist-emu in run modes 1 (PP), 2 (velocity), 3 (current) and 5 (CSP) on a real vcan bus,
driven by cansend in the manuals' sequences (docs/robstride-protocol.md §6) as another tool would
drive a drive; the motion is read from the capture, decoded by `bytewristctl decode --json`, in the
drive's active reports (switched on with byte 7 = 08, as the maker's sample program sends them).
And the daemon with a motor left in CSP: it takes it out of the mode before it runs it."""

import re
import struct
import subprocess
import time

import bytewrist_kit as kit

HOST = 0xFD
MOTOR = 1
# Decoded at RS05 ranges (the shipped config's model): one code of the 16-bit fields.
VELOCITY_CODE = 100.0 / 65535  # rad/s
TORQUE_CODE = 11.0 / 65535  # N·m
POSITION_CODE = 8 * 3.141592653589793 / 65535  # rad

PARAMS = {"run_mode": 0x7005, "iq_ref": 0x7006, "spd_ref": 0x700A, "loc_ref": 0x7016,
          "limit_spd": 0x7017, "limit_cur": 0x7018, "iqf": 0x701A, "acc_rad": 0x7022,
          "vel_max": 0x7024, "acc_set": 0x7025}


def frame(kind, data="0000000000000000", host=HOST, motor=MOTOR):
    return "%02X00%02X%02X#%s" % (kind, host, motor, data)


def write(name, value, motor=MOTOR, host=HOST):
    """A type 18: run_mode is a uint8, the rest float32, little-endian from byte 4."""
    raw = struct.pack("<B3x", value) if name == "run_mode" else struct.pack("<f", value)
    return frame(0x12, struct.pack("<H2x", PARAMS[name]).hex().upper() + raw.hex().upper(),
                 host, motor)


REPORTS_ON = frame(0x18, "0102030405060108")  # byte 7 = 08: the maker's sample program
REPORTS_OFF = frame(0x18, "0102030405060008")
ENABLE = frame(0x03)
STOP = frame(0x04)


def send(*frames):
    for f in frames:
        subprocess.run(["cansend", kit.IFACE, f], check=True)


def index_of(frames, text, start=0):
    """The first decoded frame from `start` on that is `text` (as cansend spells it)."""
    return next(i for i in range(start, len(frames)) if frames[i].get("frame") == text)


def reply_after(frames, text, motor=MOTOR):
    """The type-2 status answering the frame `text`: the first from the motor after it."""
    sent = index_of(frames, text)
    return next(i for i in range(sent + 1, len(frames))
                if frames[i]["type"] == 2 and frames[i].get("motor") == motor)


def run_in_mode(bus, mode, *sequence, seconds=2.0):
    """run_mode, reports on, enable, the mode's parameter writes; `seconds` of motion; reports off
    and a stop. Returns (the capture time of the last write, the reports in Run after its reply:
    every one of them computed after the drive took the write)."""
    mark = bus.mark()
    send(write("run_mode", mode), REPORTS_ON, ENABLE, *sequence)
    time.sleep(seconds)  # what the motor does meanwhile is read from the capture's stamps
    send(REPORTS_OFF, STOP)

    def stopped():
        frames = bus.frames(mark)
        try:
            return frames[reply_after(frames, STOP)]["mode"] == "reset" and frames
        except StopIteration:
            return None
    frames = kit.wait_until(stopped, "the stop's reset status")
    # No frame misread: the report requests with byte 7 = 08 are requests to motor 1.
    requests = [f for f in frames if f["type"] == 24 and f.get("name") == "set_active_report"]
    assert len(requests) == 2 and all(f["motor"] == MOTOR and f["host"] == HOST
                                      for f in requests), requests
    assert not [f for f in frames if f.get("motor") == HOST], "a frame read as from motor 0xFD"
    last = sequence[-1]
    taken = reply_after(frames, last)
    reports = [f for f in frames[taken:index_of(frames, REPORTS_OFF)]
               if f["type"] == 24 and f.get("name") == "active_report" and f["motor"] == MOTOR]
    assert all(f["mode"] == "run" for f in reports), "a report in Reset while enabled"
    assert len(reports) > 50, "only %d reports in Run" % len(reports)
    return frames[index_of(frames, last)]["t"], reports


def test_csp_reaches_loc_ref_without_exceeding_limit_spd(config, emulator, bus):
    emulator(config())
    _, moving = run_in_mode(bus, 5, write("limit_spd", 2.0), write("loc_ref", 1.5))
    peak = max(abs(f["velocity"]) for f in moving)
    assert peak <= 2.0 + VELOCITY_CODE, "CSP at %.4f rad/s, limit_spd 2" % peak
    assert peak > 1.95, "CSP never reached limit_spd (peak %.4f rad/s)" % peak
    assert abs(moving[-1]["position"] - 1.5) < 3 * POSITION_CODE, moving[-1]


def test_velocity_mode_ramps_at_acc_rad_to_spd_ref(config, emulator, bus):
    emulator(config())
    t_ref, moving = run_in_mode(bus, 2, write("limit_cur", 5.0), write("acc_rad", 10.0),
                                write("spd_ref", 4.0))
    # The capture stamps a report after the drive computed it and the write before the drive saw
    # it: the time between them bounds the time the ramp had.
    for f in moving:
        assert f["velocity"] <= 10.0 * (f["t"] - t_ref) + VELOCITY_CODE, (
            "%.4f rad/s %.3f s after spd_ref: faster than acc_rad" % (f["velocity"], f["t"] - t_ref))
    assert max(f["velocity"] for f in moving) <= 4.0 + VELOCITY_CODE
    assert abs(moving[-1]["velocity"] - 4.0) < 2 * VELOCITY_CODE, moving[-1]


def test_current_mode_applies_kt_times_iq_ref(config, emulator, bus):
    emulator(config())
    _, moving = run_in_mode(bus, 3, write("iq_ref", 0.2), seconds=1.5)
    # 0.2 A at 0.5 N·m/A; at the terminal speed the 0.1 N·m balances friction (0.03 + 0.02·v).
    assert all(abs(f["torque"] - 0.1) <= TORQUE_CODE for f in moving), moving[:3]
    assert abs(moving[-1]["velocity"] - 3.5) < 0.01, moving[-1]


def test_current_mode_reads_back_iq_ref_as_iqf(config, emulator, bus):
    emulator(config())
    mark = bus.mark()
    send(write("run_mode", 3), ENABLE, write("iq_ref", -0.4))
    send(frame(0x11, "1A70000000000000"))  # read iqf
    reply = kit.wait_until(lambda: [f for f in bus.frames(mark) if f.get("name") == "read_param_reply"
                                    and f.get("param") == "iqf"], "the iqf reply")
    send(STOP)
    assert abs(reply[-1]["value"] + 0.4) < 1e-6, reply[-1]


def test_pp_moves_to_loc_ref_on_a_trapezoid_at_vel_max_and_acc_set(config, emulator, bus):
    emulator(config())
    t_target, moving = run_in_mode(bus, 1, write("vel_max", 4.0), write("acc_set", 8.0),
                                   write("loc_ref", 3.0), seconds=2.5)
    peak = max(f["velocity"] for f in moving)
    assert 3.95 < peak <= 4.0 + VELOCITY_CODE, "PP peaked at %.4f rad/s, vel_max 4" % peak
    arrived = next(f for f in moving if f["position"] > 3.0 - 0.01)
    # 3 rad at 4 rad/s with 8 rad/s² ramps: 0.5 s up, 0.25 s cruise, 0.5 s down; the profile
    # passes 2.99 rad at 1.25 - sqrt(2 · 0.01 / 8) = 1.2 s, and the motor follows it within a few
    # ms (twice acc_set would be there at 0.97 s). A late report only makes it look later.
    assert arrived["t"] - t_target > 1.15, "at loc_ref %.3f s after it" % (
        arrived["t"] - t_target)
    assert abs(moving[-1]["position"] - 3.0) < 3 * POSITION_CODE, moving[-1]


def test_the_daemon_takes_a_motor_left_in_csp_out_of_it_before_running_it(config, emulator,
                                                                           daemon, bus):
    c = config()
    emulator(c)
    # Motor 2 left by another tool in CSP, enabled and holding (no target written).
    send(write("run_mode", 5, motor=2), frame(0x03, motor=2))
    kit.wait_until(lambda: [f for f in bus.frames() if f["type"] == 2 and f.get("motor") == 2
                            and f.get("mode") == "run"], "motor 2 in Run")
    mark = bus.mark()
    w = kit.Wrist(daemon(c))
    try:
        w.wait_state("ready", timeout=40)
        assert "motor id 2: run_mode was 5, now 0" in w.daemon.log_text()
        to_2 = [f for f in bus.frames(mark) if f["id"].endswith("FD02")]
        steps = [(f["type"], f.get("index"), f.get("value")) for f in to_2]
        # Read (17), stopped (4), then run_mode = 0 written (18); no enable while in ready.
        assert steps[1] == (17, "0x7005", None), steps
        assert steps.index((18, "0x7005", 0)) > steps.index((4, None, None)), steps
        assert 3 not in [t for t, _, _ in steps], "enabled without being asked"
        # Enabled, it follows a setpoint: operation control.
        w.enable()
        w.move_to(0.0, 0.0, 0.3)
        assert w.daemon.stop() == 0
    finally:
        w.close()
    # The daemon leaves it in operation control.
    read = bus.mark()
    send(frame(0x11, "0570000000000000", motor=2))
    reply = kit.wait_until(lambda: [f for f in bus.frames(read) if f.get("name") == "read_param_reply"
                                    and f.get("param") == "run_mode"],
                           "the run_mode reply")
    assert reply[-1]["value"] == 0, reply[-1]


def test_an_enable_takes_a_motor_put_in_csp_after_start_up_back_to_operation_control(
        config, bus, wrist):
    c = config()
    w = wrist(c, enable=False)
    # Another tool switches motor 3 to CSP while the daemon is ready (it stops it every cycle).
    send(write("run_mode", 5, motor=3))
    # The daemon saw that foreign command: an enable sooner than 2 s after it is refused.
    time.sleep(2.1)
    mark = bus.mark()
    w.enable()
    to_3 = [f for f in bus.frames(mark) if f["id"].endswith("FD03") and kit.from_daemon(f) or
            (f["type"] == 18 and f.get("motor") == 3)]
    kinds = [(f["type"], f.get("index"), f.get("value")) for f in to_3]
    assert (18, "0x7005", 0) in kinds, kinds[:6]
    assert kinds.index((18, "0x7005", 0)) < [k[0] for k in kinds].index(3), kinds[:6]
    # Operation control again: it follows a setpoint.
    w.move_to(0.0, 0.0, 0.3)
    w.close()
    assert w.daemon.stop() == 0
