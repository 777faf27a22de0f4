"""Gains changed at run time: `bytewristctl gains` sets a motor's kp and kd while the wrist is
enabled, status shows them, the operation frames on the bus carry them from then on (and the other
motors keep theirs), the daemon logs the change, a gain outside the config's bounds is refused with
a sentence and changes nothing, and `gains --write` puts the daemon's gains into a config file
changing nothing else in it (its comments included)."""

import json
import os
import shutil

import pytest

import bytewrist_client as bw
import bytewrist_kit as kit

# The operation frame's 16-bit fields: an RS05's Kp 0..500 and Kd 0..5 in 65535 steps.
KP_STEP, KD_STEP = 500.0 / 65535, 5.0 / 65535


def operation_frames_to(frames, motor):
    """The daemon's operation frames to `motor` that command a pose: not the damping (kp 0) of a
    reaction, which a fault a host stall caused would bring."""
    return [f for f in frames if f.get("motor") == motor and f["type"] == 1 and
            kit.from_daemon(f) and not kit.is_reaction(f)]


def test_gains_set_while_enabled_show_in_status_and_on_the_bus(config, bus, wrist):
    c = config()
    w = wrist(c)
    w.want_enabled = True
    w.move_to(0.0, 0.2, 0.0)
    done = kit.ctl("gains", "--motor", 2, "--kp", 30, "--kd", 0.6, "--json", "--socket", c.socket,
                   check=True)
    reply = json.loads(done.stdout.splitlines()[0])
    assert reply["ok"] and reply["motor"] == 2 and reply["kp"] == 30 and reply["kd"] == 0.6, reply
    # The reply comes once the loop commands them: status shows them at once.
    s = w.status()
    assert [(m["kp"], m["kd"]) for m in s["motors"]] == [(20.0, 0.4), (30.0, 0.6), (20.0, 0.4)]
    after = bus.caught_up().mark()
    cycles = s["loop"]["cycles"]
    w.wait_status(lambda s: s["state"] == "enabled" and s["loop"]["cycles"] > cycles + 50,
                  "50 cycles with the new gains")
    # Only what came after the change is decoded: decoding is slow in the guest.
    frames = [f for f in kit.decode(bus.caught_up().lines()[after:]) if f is not None]
    for motor, (kp, kd) in ((1, (20.0, 0.4)), (2, (30.0, 0.6)), (3, (20.0, 0.4))):
        sent = operation_frames_to(frames, motor)
        assert sent, "no operation frame to motor %d" % motor
        wrong = [(f["kp"], f["kd"]) for f in sent
                 if abs(f["kp"] - kp) > KP_STEP or abs(f["kd"] - kd) > KD_STEP]
        assert not wrong, "motor %d: frames with other gains than %s: %s" % (motor, (kp, kd),
                                                                             wrong[:5])
    kit.wait_until(lambda: "motor 2 (id 2) gains now kp 30, kd 0.6 (were kp 20, kd 0.4)"
                   in w.daemon.log_text(), "the change in the daemon's log")
    w.assert_enabled()


def test_gains_outside_the_bounds_or_for_no_motor_are_refused_and_change_nothing(config, wrist):
    c = config()
    w = wrist(c)
    refused = kit.ctl("gains", "--motor", 1, "--kp", 45, "--socket", c.socket)
    assert refused.returncode == 4, refused
    assert "motor 1: kp 45 is outside [10, 40] N·m/rad" in refused.stderr, refused.stderr
    refused = kit.ctl("gains", "--motor", 3, "--kd", 0.1, "--socket", c.socket)
    assert refused.returncode == 4 and "kd 0.1 is outside [0.2, 0.8]" in refused.stderr, refused
    with pytest.raises(bw.RequestRefused) as unknown:
        w.client.request({"cmd": "gains", "motor": 4, "kp": 20})
    assert "motor must be 1, 2 or 3" in str(unknown.value)
    assert [(m["kp"], m["kd"]) for m in w.status()["motors"]] == [(20.0, 0.4)] * 3
    w.assert_enabled()


def test_gains_write_puts_the_daemons_gains_into_a_config_file_and_nothing_else(config, wrist,
                                                                               workdir):
    c = config()
    wrist(c)
    kit.ctl("gains", "--motor", 3, "--kp", 12.5, "--kd", 0.25, "--socket", c.socket, check=True)
    # The shipped file, with its comments, stands for the robot's own.
    target = workdir.file("left.yaml")
    shutil.copy(os.path.join(kit.SRC, "config", "bytewrist.yaml"), target)
    with open(target) as f:
        before = f.read()
    written = kit.ctl("gains", "--write", target, "--socket", c.socket, check=True)
    assert "written into " + target in written.stdout, written.stdout
    with open(target) as f:
        after = f.read()
    line = ("  - {id: 3, model: RS05, direction: 1, zero_offset: 0.0, limit_torque: 5.5, "
            "zero_stored: false,\n     kp: %s, kd: %s}")
    assert after == before.replace(line % ("20.0", "0.4"), line % ("12.5", "0.25")), after
    assert after != before
    kit.ctl("check-config", target, check=True)
