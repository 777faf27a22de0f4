"""Faults while the wrist moves: the latched cases (the daemon names the fault, damps and stops
every motor, refuses enable until the cause is gone and clear-fault is accepted, then runs again)
and the tolerated ones (it stays enabled, keeps cycling and tracking). Reaction times are counted
in the daemon's own cycles on the bus (its type-1 frames), so a host stall never makes them fail."""

import csv
import os
import re
import subprocess
import time

import pytest

import bytewrist_client as bw
import bytewrist_kit as kit

FEEDBACK_CYCLES = 10  # the shipped timeouts.feedback 20 ms at 500 Hz (checked in each test)
# A bound on a reaction, beyond the cycles its rule needs: the emulator logs an injection (t0) a
# little after it applies it, and the capture, below the drives and the loop, may write its lines
# late (its times are the kernel's receive stamps).
SLACK_CYCLES = 10
# The window rule of replies_missing: more than 32 of the last 64 commands unanswered.
WINDOW_CYCLES = 64


class Latched:
    def __init__(self, injection, motor, reason, names=None, cause_stays=False, silent=False,
                 detected_by=None, clear=None):
        self.injection = injection
        self.motor = motor
        # the latched reason starts with this (or with one of these)
        self.reason = reason if isinstance(reason, tuple) else (reason,)
        self.names = names  # drive fault names, one of which the reason must carry
        self.cause_stays = cause_stays  # clear-fault is refused until the emulator clears it
        self.silent = silent  # the motor cannot answer: it cannot confirm its stop
        self.detected_by = detected_by  # bound, in the daemon's cycles from the injection
        self.clear = clear or "clear %d" % motor


LATCHED = {
    "encoder": Latched("fault 1 encoder", 1, "motor_fault_bits: motor 1 (id 1)",
                       names=("magnetic_encoder", "position_initialization")),
    "over_current": Latched("fault 2 over_current", 2, "motor_fault_bits: motor 2 (id 2)",
                            names=("over_current",)),
    "over_temperature": Latched("fault 1 over_temperature", 1, "motor_fault_bits: motor 1 (id 1)",
                                names=("over_temperature",)),
    "under_voltage": Latched("fault 3 under_voltage", 3, "motor_fault_bits: motor 3 (id 3)",
                             names=("under_voltage",), cause_stays=True),
    # Stopped while still silent: the daemon cannot confirm that motor's stop and says so.
    "silent, unplugged": Latched("silent 2", 2, "motor_silent", silent=True, cause_stays=True,
                                 detected_by=FEEDBACK_CYCLES + SLACK_CYCLES),
    # Answers again: clear-fault refused while silent, accepted after; runs again.
    "silent, back": Latched("silent 3", 3, "motor_silent", cause_stays=True,
                            detected_by=FEEDBACK_CYCLES + SLACK_CYCLES),
    # The in-a-row rule (more than feedback-timeout cycles) and the silence rule (no reply for
    # 20 ms) fall on the same cycle and silence is checked first, so a 70 % loss latches through
    # the window rule (more than 32 of 64 lost) or, after 11 losses in a row, as a silent motor.
    "drop 70%": Latched("drop 2 0.7", 2, ("replies_missing: motor 2", "motor_silent: motor 2"),
                        detected_by=WINDOW_CYCLES + SLACK_CYCLES),
    # 300 ms late is 150 cycles: no reply at all for 300 ms, i.e. a silent motor after the
    # feedback timeout (silence is checked before the misses in a row, which count as long).
    "late 300ms": Latched("late 1 300ms", 1, ("motor_silent: motor 1", "replies_missing: motor 1"),
                          detected_by=FEEDBACK_CYCLES + SLACK_CYCLES),
    # The drive drops to reset by itself (as after its own canTimeout or a power glitch): its next
    # status says so.
    "left run mode": Latched("reset 2", 2, "left_run_mode: motor 2 (id 2)",
                             detected_by=1 + SLACK_CYCLES),
    # Up to 400 ms late, in any order: silences of more than 20 ms within the first cycles.
    "jitter 400ms": Latched("jitter 3 400ms", 3, ("motor_silent: motor 3",
                                                   "replies_missing: motor 3"),
                            detected_by=FEEDBACK_CYCLES + SLACK_CYCLES),
}


def reaction_on_bus(frames, t0):
    """The daemon's first damping or stop frame after t0, and per motor its first stop frame and
    the first reset status after it."""
    after = [f for f in frames if f["t"] >= t0]
    react = next((f for f in after if kit.is_reaction(f)), None)
    stops, resets = {}, {}
    for m in (1, 2, 3):
        stops[m] = next((f for f in after if f["type"] == 4 and f["motor"] == m and
                         kit.from_daemon(f)), None)
        if stops[m]:
            resets[m] = next((f for f in after if kit.is_status(f) and f["motor"] == m and
                              f["t"] >= stops[m]["t"] and f["mode"] == "reset"), None)
    return react, stops, resets


@pytest.mark.parametrize("case", LATCHED.values(), ids=LATCHED.keys())
def test_a_fault_while_moving_latches_stops_every_motor_and_clears_only_without_its_cause(
        case, config, bus, wrist):
    c = config()
    assert round(c.data["timeouts"]["feedback"] / c.period) == FEEDBACK_CYCLES
    w = wrist(c)
    w.move_to(0.2, -0.1, 0.3)
    w.set(-0.1, 0.25, -0.2)  # moving again when the fault comes
    w.assert_enabled()
    w.expect_faults = case.reason
    w.emulator.inject(case.injection)
    s = w.wait_state("fault", timeout=60)
    assert s["fault"].startswith(case.reason) and ("motor %d" % case.motor) in s["fault"], s["fault"]
    print("latched: %s" % s["fault"])
    if case.names:
        assert any(n in s["fault"] for n in case.names), s["fault"]
    reporting = 2 if case.silent or case.injection.startswith("silent") else 3
    w.wait_status(lambda s: w.stopped_motors(s) >= reporting, "%d motors in reset" % reporting)

    t0 = w.emulator.injection_time(case.injection)

    def reaction_captured():  # the capture runs below the drives and the loop: it may lag
        frames = bus.frames()
        react, stops, resets = reaction_on_bus(frames, t0)
        return react and all(stops.values()) and sum(1 for f in resets.values() if f) >= \
            reporting and (frames, react, stops, resets)
    frames, react, stops, resets = kit.wait_until(
        reaction_captured, "a damping or stop frame, stop frames to every motor and %d reset "
        "statuses on the bus" % reporting)
    if case.detected_by is not None:
        cycles = kit.daemon_cycles_between(frames, t0, react["t"])
        print("reacted %d cycles after the injection (bound %d)" % (cycles, case.detected_by))
        assert cycles <= case.detected_by, "noticed after %d cycles" % cycles
    else:  # a drive fault: the reaction follows its first sign on the bus within a few cycles
        # (the first in the capture: nothing else raises fault bits here; the emulator logs t0 a
        # little after the fault is on the bus, which at 2 ms a cycle may be after the reaction)
        sign = next(f for f in frames if f["type"] == 21 or (kit.is_status(f) and f.get("faults")))
        react = next(f for f in frames if f["t"] >= sign["t"] - 0.05 and kit.is_reaction(f))
        assert sign["t"] <= react["t"], "reacted before the fault was on the bus"
        assert kit.daemon_cycles_between(frames, sign["t"], react["t"]) <= 10

    # The flight recorder was written when the fault latched.
    kit.wait_until(lambda: os.path.getsize(c.recorder) > 0 if os.path.exists(
        c.recorder) else False, "the flight recorder")
    rows = list(csv.reader(open(c.recorder)))
    assert "rpy_cmd_roll" in rows[0] and len(rows) > 10, rows[:2]
    # Latched: enable refused, still in fault; a setpoint refused and nothing changes after it:
    # not the target, not the command, and no stiff frame on the bus.
    with pytest.raises(bw.RequestRefused):
        w.client.enable()
    before = w.status()
    assert before["state"] == "fault"
    with pytest.raises(bw.RequestRefused):
        w.client.set(0.3, -0.3, 0.6)
    mark = bus.mark()
    time.sleep(0.3)
    after = w.status()
    assert after["state"] == "fault" and after["loop"]["cycles"] > before["loop"]["cycles"]
    # In fault both stand for the measured pose, whose FK (warm-started) moves in its last bits.
    moved = max(abs(a - b) for key in ("rpy_target", "rpy_cmd", "rpy_goal")
                for a, b in zip(after[key], before[key]))
    assert moved < 1e-9, "a refused set changed the target or the command: %s" % after
    stiff = [f for f in kit.decode(bus.lines()[mark:])  # those 0.3 s only: decoding is slow here
             if f and f["type"] == 1 and kit.from_daemon(f) and f.get("kp", 0) > 0]
    assert not stiff, "a stiff frame on the bus after the refused set: %s" % stiff[:1]

    if case.cause_stays:
        with pytest.raises(bw.RequestRefused) as refused:
            w.client.clear_fault()
        assert "still present" in refused.value.error
        assert w.status()["state"] == "fault"
        refusal = kit.ctl("clear-fault", "--socket", c.socket)
        assert refusal.returncode == 4 and "still present" in refusal.stderr
    if case.silent:
        kit.limit_check(c, bus, pose_rate=True)
        w.close()
        assert w.daemon.stop() == 2, "bytewristd claimed a clean stop with a silent motor"
        assert "no reset status confirmed the stop of" in w.daemon.log_text()
        return
    w.emulator.inject(case.clear)
    if case.injection.startswith(("late", "jitter")):
        # Replies the emulator held back before the clear still come, late: let them out before
        # enabling, or the stale reset statuses of the latched state read as left_run_mode.
        time.sleep(1.0)

    def cleared():
        try:
            return w.client.clear_fault()
        except bw.RequestRefused:
            return None
    kit.wait_until(cleared, "clear-fault to be accepted")
    w.wait_state("ready")
    w.expect_faults = ()
    w.enable()
    w.move_to(0.1, 0.1, 0.0)
    kit.limit_check(c, bus, pose_rate=True)
    w.close()
    assert w.daemon.stop() == 0


# (injection, misses counted). A reply counts for a cycle when it is in by that cycle's read, and
# every motor gets a command every cycle: a reply that is constantly 5 ms late (2.5 cycles) is
# answered every cycle once the replies flow again, so only the first cycles after the injection
# miss and no miss is required; jitter within a period likewise; 5 % drops are misses.
TOLERATED = {
    "drop 5% all": ("drop all 0.05", True),
    "late 5ms": ("late 1 5ms", False),
    # Half a period at the shipped 500 Hz (the bench drives: p95 0.25 ms, max about 5 ms); a
    # jitter of several periods is a motor whose replies go missing, not a tolerable one.
    "jitter 1ms all": ("jitter all 1ms", False),
}


LINE = re.compile(r"^\((\d+\.\d+)\) \S+ ([0-9A-F]{8})#")


def reply_delays(lines, motor):
    """Per command of the daemon to `motor` (type 1, ID ...FF<motor>), the delay of that motor's
    next status (type 2 to the host) on the bus, when it came before the next command. Read from
    the capture's lines directly: decoding a whole capture at 500 Hz costs the guest minutes."""
    delays, pending = [], None
    for line in lines:
        m = LINE.match(line)
        if not m:
            continue
        t, can_id = float(m.group(1)), int(m.group(2), 16)
        kind = can_id >> 24
        if kind == 1 and can_id & 0xFF == motor:
            pending = t
        elif kind == 2 and (can_id >> 8) & 0xFF == motor and pending is not None:
            delays.append(t - pending)
            pending = None
    return delays


def assert_injection_showed(injection, before, after, bus, mark):
    """The tolerated fault did reach the daemon (a test of tolerance proves nothing without it).
    late: motor 1 missed replies after the injection (the first cycles, until the late replies
    flow). jitter: motor 2's reply delays on the bus (the capture's kernel timestamps) spread over
    at least half the 1 ms. A stall only lengthens a delay, so this never fails for the host's
    sake."""
    if injection.startswith("late"):
        missed = after["motors"][0]["reply_misses"] - before["motors"][0]["reply_misses"]
        assert missed > 0, "motor 1 missed no reply after '%s'" % injection
    elif injection.startswith("jitter"):
        delays = sorted(reply_delays(bus.lines()[mark:], 2))
        assert len(delays) > 10, "too few of motor 2's replies on the bus: %d" % len(delays)
        spread = delays[len(delays) * 9 // 10] - delays[len(delays) // 10]
        assert spread >= 0.0005, "motor 2's replies show no jitter (10-90 %% spread %.4f s)" % spread


def loop_counts(s):
    return s["loop"]["cycles"], s["loop"]["overruns"]


def assert_kept_cycling(before, after, what):
    """The loop went on cycling. Its overruns are printed, not bounded: on the shared host an
    overrun is a stall of the host as often as of the daemon."""
    ran, late = after[0] - before[0], after[1] - before[1]
    assert ran > 0, "the loop did not cycle during %s" % what
    print("%s: the loop ran %d cycles, %d overruns" % (what, ran, late))


@pytest.mark.parametrize("injection, misses_counted", TOLERATED.values(), ids=TOLERATED.keys())
def test_a_tolerable_fault_keeps_the_wrist_enabled_and_tracking(injection, misses_counted,
                                                                 config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(0.2, 0.1, 0.0)
    s = w.status()
    misses, before, before_status = s["bus"]["reply_misses"], loop_counts(s), s
    w.emulator.inject(injection)
    mark = bus.mark()
    for pose in ((0.3, 0.2, 0.5), (-0.3, 0.3, -0.5), (0.1, -0.4, 1.0), (0.0, 0.0, 0.0)):
        w.move_to(*pose)
        w.assert_enabled()
    end = time.monotonic() + 4
    while time.monotonic() < end:
        s = w.assert_enabled()
        time.sleep(0.05)
    assert_kept_cycling(before, loop_counts(s), injection)
    print("%s: %d reply misses after the injection" % (injection,
                                                       s["bus"]["reply_misses"] - misses))
    if misses_counted:
        assert s["bus"]["reply_misses"] > misses, "no reply miss counted"
    assert_injection_showed(injection, before_status, s, bus, mark)
    kit.limit_check(c, bus, pose_rate=True)
    w.close()
    assert w.daemon.stop() == 0


def test_a_flood_from_another_node_is_tolerated(config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(0.0, 0.0, 0.0)
    before = loop_counts(w.status())
    # Standard frames back to back, a bounded count (inside user-mode Linux every receiver of
    # each frame, the emulator at SCHED_FIFO first, takes its turn: cangen manages a few hundred a
    # second there), while the wrist moves.
    flood = subprocess.Popen(["cangen", kit.IFACE, "-g", "0", "-n", "2000", "-i", "-L", "8"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        w.move_to(0.3, -0.3, 0.6)
        while flood.poll() is None:
            w.assert_enabled()
            time.sleep(0.1)
        assert flood.returncode == 0, "cangen failed"
    finally:
        if flood.poll() is None:
            flood.kill()
            flood.wait()
    s = w.assert_enabled()
    assert_kept_cycling(before, loop_counts(s), "the flood")
    # (Shown, not bounded: a capture that lost frames fails the limit check below.)
    standard = [l for l in bus.text().splitlines() if re.search(r" [0-7][0-9A-F]{2}#", l)]
    print("the capture saw %d of the 2000 standard frames" % len(standard))
    kit.limit_check(c, bus, pose_rate=True)
    w.close()
    assert w.daemon.stop() == 0


def test_the_bus_going_down_latches_interface_lost_and_recovers_once_it_is_back(
        config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(0.2, 0.1, 0.0)
    w.set(-0.2, 0.3, 0.5)
    w.assert_enabled()
    w.expect_faults = ("interface_lost",)
    try:
        subprocess.run(["ip", "link", "set", "dev", kit.IFACE, "down"], check=True)
        down_done = time.monotonic()  # CLOCK_MONOTONIC, the recorder's clock (t_s)
        s = w.wait_state("fault")
        assert s["fault"].startswith("interface_lost"), s["fault"]
        kit.wait_until(lambda: os.path.exists(c.recorder) and
                       os.path.getsize(c.recorder) > 0, "the flight recorder")
        rows = list(csv.DictReader(open(c.recorder)))
        before = [float(r["t_s"]) for r in rows if float(r["t_s"]) < down_done]
        after = [r for r in rows if float(r["t_s"]) >= down_done]
        # The same clock on both sides: the recorder ran up to the moment the link went down.
        assert before and down_done - before[-1] < 1.0, (
            "no recorder row in the second before the link went down (the last at %s, down at "
            "%.3f): the clocks do not compare" % (before[-1:] or None, down_done))
        # The dump ends in the cycle that latched, its last row naming the fault; its rows after
        # the link went down are the daemon's cycles up to the latch (none when the latch came
        # before `ip` returned).
        assert rows[-1]["fault"] == "interface_lost", rows[-1]
        assert len(after) <= 10, "interface_lost latched %d cycles after the link was down" % (
            len(after))
        with pytest.raises(bw.RequestRefused):
            w.client.clear_fault()
        mark = bus.mark()
        time.sleep(0.5)  # five canTimeouts (0.1 s) without a frame: the drives drop to reset
    finally:
        subprocess.run(["ip", "link", "set", "dev", kit.IFACE, "up"], check=True)
    assert w.status()["state"] == "fault", "the fault cleared itself when the bus came back"

    def first_statuses_say_reset():
        first = {}
        for f in bus.frames(mark):
            if f["type"] == 2 and f["motor"] not in first:
                first[f["motor"]] = f["mode"]
        return sorted(first) == [1, 2, 3] and set(first.values()) == {"reset"}

    def cleared():
        try:
            return w.client.clear_fault()
        except bw.RequestRefused:
            return None
    kit.wait_until(cleared, "clear-fault to be accepted once the bus is back")
    kit.wait_until(first_statuses_say_reset, "every motor's first status after the bus is back "
                   "to say reset")
    w.wait_state("ready")
    w.expect_faults = ()
    w.enable()
    w.move_to(0.1, -0.2, 0.3)
    kit.limit_check(c, bus, pose_rate=True)
    w.close()
    assert w.daemon.stop() == 0


def test_over_temperature_building_up_under_load_latches_and_stops(config, bus, wrist):
    # Hot drives (ambient 118 degC, strong friction, copper losses scaled up): heat builds within
    # the test until a drive crosses its own threshold; nothing is injected. The drives' threshold
    # is set below the daemon's limits here (the daemon's own rule: test_temperature.py), so that
    # the drive's own fault is what latches.
    c = config(limits={"temperature_warning": 128, "temperature_fault": 130})
    w = wrist(c, emu_args=["--ambient", "118", "--coulomb", "0.1", "--heating", "150",
                           "--over-temperature", "125"])
    w.expect_faults = ("motor_fault_bits",)  # the fault this test is about: at any moment
    start = max(m["temperature"] for m in w.status()["motors"])
    peak = start
    poses = ((0.4, 0.2, 0.8), (-0.3, -0.4, -0.8))
    for i in range(240):
        s = w.status()
        peak = max([peak] + [m["temperature"] for m in s["motors"]])
        if s["state"] != "enabled":
            break
        if i % 5 == 0:
            w.set(*poses[(i // 5) % 2])
        time.sleep(0.1)
    s = w.wait_state("fault")
    assert "over_temperature" in s["fault"], s["fault"]
    assert peak - start >= 5, "the temperature did not build up in status (%s -> %s)" % (
        start, peak)
    w.wait_status(lambda s: w.stopped_motors(s) == 3, "every motor in reset")
    frames = bus.caught_up().frames()
    sign = next((f for f in frames if f["type"] == 21 or (f["type"] == 2 and f.get("faults"))),
                None)
    assert sign is not None, "no over-temperature fault frame on the bus"
    react = next((f for f in frames if f["t"] >= sign["t"] and kit.is_reaction(f)), None)
    assert react is not None, "no damping or stop frame after the fault"
    assert kit.daemon_cycles_between(frames, sign["t"], react["t"]) <= 10
    kit.limit_check(c, bus, pose_rate=True)
    w.close()
    assert w.daemon.stop() == 0
