"""The velocity-scale check on a real vcan bus: `bytewristctl commission` against emulated drives
whose velocity range is the model's (it agrees) or 0.66 of it, as an RS05 with the Python SDK's
±33 rad/s would be (it says so), and the daemon's run-time estimate of the same ratio in status."""

import json
import re
import signal
import subprocess
import time

import bytewrist_kit as kit

SCALED = ["--velocity-scale", "0.66"]
GENTLE = {"limits": {"max_velocity": 1.0, "max_acceleration": 10.0}}  # first-run limits


def commission(c, *args):
    result = kit.ctl("commission", "--yes", "--json", "--config", c.path, "--iface", kit.IFACE,
                     *args)
    motors = [json.loads(l) for l in result.stdout.splitlines() if l.strip()]
    print("commission:", [(m["id"], round(m["velocity_scale"], 3)) for m in motors])
    return result, motors


def last_host_frame_to(frames, motor):
    return [f for f in frames if kit.from_daemon(f) and f.get("motor") == motor][-1]


def test_commission_finds_that_drives_with_the_models_ranges_agree(config, bus, emulator):
    c = config()
    emulator(c)
    result, motors = commission(c)
    assert result.returncode == 0, result.stderr
    assert [m["id"] for m in motors] == [1, 2, 3]
    for m in motors:
        assert abs(m["velocity_scale"] - 1.0) < 0.05, m   # 1.03 seen under load
        assert m["agrees"] and m["verdict"] == "ranges agree with the manual", m
        assert m["travel"] > 0.18, m                 # swept ±0.1 rad
        assert abs(m["returned"]) < 0.01, m          # and back where it started
        assert m["torque_scale"] is None
    frames = bus.caught_up().frames()
    for motor in (1, 2, 3):
        assert last_host_frame_to(frames, motor)["type"] == 4, "motor %d left enabled" % motor


def test_commission_catches_a_drive_with_a_velocity_range_of_066_times_the_models(
        config, bus, emulator):
    c = config()
    emulator(c, args=SCALED)
    result, motors = commission(c)
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert [m["id"] for m in motors] == [1, 2, 3]
    for m in motors:
        assert abs(m["velocity_scale"] - 0.66) < 0.05, m
        assert not m["agrees"], m
        assert re.match(r"velocity scale off by ×0\.[67]\d: the drive", m["verdict"]), m
        assert ("the drive may use other ranges (e.g. the SDK's) or the config's `model` is "
                "wrong" in m["verdict"]), m
        assert "RS00" in m["verdict"], m             # ±33 rad/s is the manual's RS00 range
    frames = bus.caught_up().frames()
    for motor in (1, 2, 3):
        assert last_host_frame_to(frames, motor)["type"] == 4, "motor %d left enabled" % motor


def test_commission_stops_the_motor_it_sweeps_on_ctrl_c(config, bus, emulator):
    c = config()
    emu = emulator(c)
    proc = subprocess.Popen([kit.CTL, "commission", "--yes", "--config", c.path, "--iface",
                             kit.IFACE], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, stdin=subprocess.DEVNULL)
    kit.wait_until(lambda: "mode run" in emu.log_text(), "motor 1 to be enabled")
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=kit.WAIT)
    assert proc.returncode == 1, (out, err)
    assert "interrupted" in err
    frames = bus.caught_up().frames()
    assert last_host_frame_to(frames, 1)["type"] == 4
    statuses = [f for f in frames if kit.is_status(f) and f["motor"] == 1]
    assert statuses[-1]["mode"] == "reset"


def move_around_and_read_status(wrist):
    """Moves every motor about 3 rad in all, set by set (the estimate needs a few tenths)."""
    for _ in range(2):
        for pose in ((0.3, 0, 0), (-0.3, 0, 0), (0, 0.3, 0), (0, -0.3, 0)):
            wrist.move_to(*pose, tolerance=0.05)
    s = wrist.status()
    print("status velocity_scale:", [m["velocity_scale"] for m in s["motors"]])
    return s


def test_status_warns_of_a_velocity_scale_that_stays_off_while_the_wrist_moves(config, wrist):
    c = config(**GENTLE)
    w = wrist(c, emu_args=SCALED)
    s = move_around_and_read_status(w)
    for i, m in enumerate(s["motors"]):
        assert m["velocity_scale"] is not None, m
        assert abs(m["velocity_scale"] - 0.66) < 0.05, m
        assert re.search(r"off by ×0\.6\d while moving", m["velocity_scale_warning"]), m
        assert ("motors[%d].model" % i) in m["velocity_scale_warning"], m


def test_status_shows_a_velocity_scale_near_one_and_no_warning_for_matching_drives(
        config, wrist):
    c = config(**GENTLE)
    w = wrist(c)
    before = w.status()
    assert all(m["velocity_scale"] is None for m in before["motors"])  # nothing moved yet
    s = move_around_and_read_status(w)
    for m in s["motors"]:
        assert abs(m["velocity_scale"] - 1.0) < 0.05, m
        assert m["velocity_scale_warning"] is None, m
