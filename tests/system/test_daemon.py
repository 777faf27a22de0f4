"""The daemon against emulated drives on the bus: start-up, enable, tracking, stop, kill, restart,
and the shipped client and CLI driving it. Faults are in test_faults.py."""

import csv
import math
import os
import signal
import subprocess

import pytest

import bytewrist_client as bw
import bytewrist_kit as kit

# Two steps of the RS05's 16-bit position field (8 pi over 65535): "the same position" on the bus.
POSITION_RESOLUTION = 2 * 8 * math.pi / 65535


def first_commands_are_measured_positions(frames):
    """Per motor: its enable (type 3) comes before its first command (type 1), and that first
    command is the position the motor last reported before it (no jump on enable)."""
    for motor in (1, 2, 3):
        mine = [f for f in frames if f.get("motor") == motor]
        commands = [i for i, f in enumerate(mine) if f["type"] == 1 and kit.from_daemon(f)]
        enables = [i for i, f in enumerate(mine) if f["type"] == 3 and kit.from_daemon(f)]
        assert commands, "motor %d was never commanded" % motor
        assert enables and enables[0] < commands[0], "motor %d: commanded before enabled: %s" % (
            motor, [(f["type"], f.get("name"), f.get("kp")) for f in mine[:commands[0] + 1]])
        reported = [f for f in mine[:commands[0]] if kit.is_status(f)]
        assert reported, "motor %d: no status before its first command" % motor
        jump = abs(mine[commands[0]]["position"] - reported[-1]["position"])
        assert jump < POSITION_RESOLUTION, "motor %d jumps %.5f rad on enable" % (motor, jump)


def test_startup_finds_sets_up_each_motor_in_order_and_reaches_ready(config, bus, wrist):
    c = config()
    w = wrist(c, inject=["position 1 0.1"], enable=False)
    s = w.status()
    assert [m["mode"] for m in s["motors"]] == ["reset"] * 3
    assert [m["id"] for m in s["motors"]] == [1, 2, 3]
    assert s["fault"] is None
    assert "measured pose rpy" in w.daemon.log_text()
    requests = [f for f in bus.frames() if f.get("host") == 253 and f["type"] in (0, 3, 4, 17, 18)
                and f.get("name") != "feedback" and not f["id"].endswith("FD")]
    for motor in (1, 2, 3):
        steps = []
        for f in (f for f in requests if f["motor"] == motor):
            step = (f["type"], f.get("index"), f.get("value"))
            if step not in steps:
                steps.append(step)
        # found (type 0), run_mode read (17), stopped (4), then parameter writes (18)
        assert [(t, i) for t, i, _ in steps][:3] == [(0, None), (17, "0x7005"), (4, None)], steps
        writes = [(i, v) for t, i, v in steps if t == 18]
        assert ("0x7005", 0) in writes, writes  # operation control
        assert ("0x7028", 2000) in writes, writes  # canTimeout 0.1 s in 50 us ticks
        assert not any(t == 3 for t, _, _ in steps), "enabled without being asked"
    assert w.daemon.stop() == 0


def test_each_thread_of_the_daemon_is_named_for_its_job(config, wrist):
    w = wrist(config(), enable=False)
    tasks = "/proc/%d/task" % w.daemon.pid
    names = set()
    for task in os.listdir(tasks):
        with open(os.path.join(tasks, task, "comm")) as comm:
            names.add(comm.read().strip())
    assert {"bw-loop", "bw-socket", "bw-monitor", "bw-signals"} <= names, names
    assert w.daemon.stop() == 0


def test_startup_with_a_motor_missing_is_refused_naming_it(config, bus, emulator, daemon):
    c = config()
    elsewhere = config(name="emu.yaml", motors=[dict(m, id=5) if m["id"] == 3 else m
                                                for m in c.data["motors"]])
    emulator(elsewhere)
    d = daemon(c)
    assert d.wait(60) != 0, "bytewristd started without motor 3"
    assert "motor 3 (id 3) did not answer the device-ID request" in d.log_text()
    assert not os.path.exists(c.socket), "the socket exists although start-up failed"
    assert not [f for f in bus.caught_up().frames() if f.get("motor") == 3 and f["type"] == 3]


def test_enable_at_a_non_home_pose_commands_the_measured_positions_first(config, bus, wrist):
    wrist(config(), inject=["position 1 0.3", "position 2 -0.2", "position 3 0.25"])
    kit.wait_until(lambda: any(f["type"] == 1 for f in bus.frames()), "type-1 frames")
    first_commands_are_measured_positions(bus.frames())


def test_setpoints_are_tracked_and_yaw_crosses_pi_the_short_way(config, bus, wrist):
    c = config()
    w = wrist(c)
    reply, _ = w.move_to(0.3, -0.2, 0.5)
    assert reply["clamped"] is False, reply
    w.move_to(0.1, 0.2, 3.0)
    # -3.0 is 0.28 rad further on across pi: the measured (multi-turn) yaw goes to 2 pi - 3.
    w.set(0.1, 0.2, -3.0)
    w.wait_status(lambda s: abs(s["rpy_meas"][2] - (2 * math.pi - 3.0)) < 0.03,
                  "the measured yaw to cross pi the short way", 60)
    assert kit.limit_check(c, bus) > 0
    assert w.daemon.stop() == 0


def test_sigterm_while_moving_stops_every_motor_and_exits_0(config, bus, wrist):
    c = config()
    w = wrist(c)
    w.set(0.0, 0.0, 2.5)
    w.wait_status(lambda s: abs(s["rpy_meas"][2]) > 0.2, "the wrist to start moving")
    assert w.daemon.stop() == 0
    assert "all motors stopped" in w.daemon.log_text()
    frames = bus.caught_up().frames()
    for motor in (1, 2, 3):
        sent = [f for f in frames if f.get("motor") == motor and kit.from_daemon(f)]
        replies = [f for f in frames if f.get("motor") == motor and f["type"] == 2]
        assert any(f["type"] == 1 for f in sent), "motor %d was never commanded" % motor
        assert sent[-1]["type"] == 4, "the last frame to motor %d is not a stop" % motor
        assert replies[-1]["mode"] == "reset", "motor %d did not confirm reset" % motor
    kit.limit_check(c, bus)


def test_sigkill_leaves_the_stop_to_the_motors_cantimeout_and_a_restart_does_not_jump(
        config, bus, wrist, daemon):
    c = config()
    w = wrist(c)
    w.move_to(0.3, -0.2, 0.4)
    # Active reports (type 24 every 10 ms): the bus itself shows when each drive left run mode.
    for motor in (1, 2, 3):
        subprocess.run(["cansend", kit.IFACE, "1800FD%02X#0102030405060100" % motor])
    kit.wait_until(lambda: {f["motor"] for f in bus.frames() if f["type"] == 24} == {1, 2, 3},
                   "active reports from every motor")
    w.close()
    w.daemon.stop(signal.SIGKILL)

    def every_motor_reported_reset():
        frames = bus.frames()
        last = max(f["t"] for f in frames if kit.from_daemon(f))
        after = [f for f in frames if f["t"] > last and kit.is_status(f)]
        return all(any(f["motor"] == m and f["mode"] == "reset" for f in after)
                   for m in (1, 2, 3)) and (frames, last)
    frames, last = kit.wait_until(every_motor_reported_reset, "every motor to report reset")
    for motor in (1, 2, 3):
        after = [f for f in frames if f["t"] > last and kit.is_status(f) and f["motor"] == motor]
        first_reset = next(i for i, f in enumerate(after) if f["mode"] == "reset")
        # Still in run after the daemon's last frame: it dropped on its own timeout, not a stop.
        assert first_reset > 0 and after[0]["mode"] == "run", (motor, after[:3])
    for motor in (1, 2, 3):
        subprocess.run(["cansend", kit.IFACE, "1800FD%02X#0102030405060000" % motor])
    # Restart: ready at the pose the wrist was left in, and enable without a jump.
    again = kit.Wrist(daemon(c, name="restarted"))
    s = again.wait_state("ready", timeout=40)
    assert kit.pose_error(s["rpy_meas"], [0.3, -0.2, 0.4]) < 0.05, s["rpy_meas"]
    mark = bus.mark()
    again.enable()
    kit.wait_until(lambda: any(f["type"] == 1 for f in bus.frames(mark)), "type-1 frames")
    first_commands_are_measured_positions(_enable_window(bus, mark))
    again.move_to(0.0, 0.0, 0.0)
    kit.limit_check(c, bus)
    again.close()
    assert again.daemon.stop() == 0


def _enable_window(bus, mark):
    """The frames from a mark on, with the last status of each motor before it prepended (the
    position the first command must match)."""
    before = []
    frames = bus.frames()
    cut = next(i for i, f in enumerate(frames) if f["line"] >= mark)
    for motor in (1, 2, 3):
        statuses = [f for f in frames[:cut] if kit.is_status(f) and f["motor"] == motor]
        before += statuses[-1:]
    return before + frames[cut:]


def test_the_python_client_drives_the_daemon(config, wrist):
    w = wrist(config(), enable=False)
    s = w.status()
    assert s["fault"] is None and [m["id"] for m in s["motors"]] == [1, 2, 3]
    assert max(abs(v) for v in s["rpy_meas"]) < 0.02, s["rpy_meas"]
    w.enable()
    reply, _ = w.move_to(0.1, 0.2, -0.3, tolerance=0.02)
    assert reply["clamped"] is False
    with w.client.subscribe(hz=50) as statuses:
        received = [next(statuses) for _ in range(5)]
        w.assert_enabled()  # this connection stays usable
    assert all(s["state"] == "enabled" for s in received)
    times = [s["t"] for s in received]
    assert times == sorted(times)
    reply = w.client.set(0.0, 0.9, 0.0)
    assert reply["clamped"] is True and math.hypot(*reply["rpy"][:2]) <= 0.7
    try:
        w.client.request({"cmd": "launch"})
        raise AssertionError("an unknown command was accepted")
    except bw.RequestRefused as refused:
        assert refused.reply.get("code") == "unknown_command"
    w.set(0.0, 0.0, 0.0)
    w.disable()
    assert w.daemon.stop() == 0


def test_every_frame_of_the_circle_at_the_clamp_radius_commands_a_pose_inside_the_limit(
        config, bus, wrist):
    c = config()
    w = wrist(c)
    # The bus check computes the pose the motors are commanded to after each frame, mixes of two
    # cycles' positions included: at the shipped rate one cycle's step keeps every mix inside.
    kit.ctl("circle", "--period", 2, "--cycles", 1, "--socket", c.socket, check=True)
    w.close()
    assert w.daemon.stop() == 0
    kit.limit_check(c, bus)


def test_the_cli_drives_the_daemon_through_the_circle_and_records_it(config, bus, wrist, workdir):
    c = config()
    w = wrist(c, enable=False)
    sock = ["--socket", c.socket]
    assert "state ready" in kit.ctl("status", *sock, check=True).stdout
    kit.ctl("enable", *sock, check=True)
    w.wait_state("enabled")
    kit.ctl("set", *sock, 0.1, -0.1, 0, check=True)
    out = workdir.file("circle.csv")
    kit.ctl("circle", "--period", 2, "--cycles", 2, "--record", out, *sock, check=True)
    rows = list(csv.DictReader(open(out)))
    assert len(rows) > 100, len(rows)
    for key in ("t_s", "rpy_cmd_roll", "rpy_cmd_pitch", "rpy_cmd_yaw", "rpy_meas_roll",
                "rpy_meas_pitch", "rpy_meas_yaw"):
        assert all(r[key] != "" for r in rows), "empty %s cells" % key
    commanded = [math.hypot(float(r["rpy_cmd_roll"]), float(r["rpy_cmd_pitch"])) for r in rows]
    measured = [math.hypot(float(r["rpy_meas_roll"]), float(r["rpy_meas_pitch"])) for r in rows
                if r["state"] == "enabled"]
    assert 0.6 < max(commanded) <= 0.7, max(commanded)
    assert 0.6 < max(measured) < 0.7, max(measured)  # the wrist followed the circle
    cycles = [int(r["cycles"]) for r in rows]
    assert all(b > a for a, b in zip(cycles, cycles[1:])), "a loop cycle recorded twice"
    record = workdir.file("record.csv")
    kit.ctl("record", "--duration", 0.5, *sock, record, check=True)
    assert open(record).readline().startswith("t_s,state,rpy_cmd_roll")
    w.close()
    assert w.daemon.stop() == 0
    assert kit.ctl("status", *sock).returncode == 3, "status without a daemon must exit 3"

