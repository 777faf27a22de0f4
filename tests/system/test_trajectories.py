"""Trajectories on the bus: a policy's overlapping chunks joined into one motion, points outside the
workspace kept off the bus, the paper's fastest circle as one trajectory, and the request's rules
(refused while not enabled, bad points refused with nothing changed, a set ending it)."""

import json
import math
import random
import socket
import threading
import time

import pytest

import bytewrist_client as bw
import bytewrist_kit as kit

RADIUS = 0.7  # the workspace limit of the shipped config
# A motor's commanded velocity may change this much from one cycle to the next (rad/s): the
# shipped limits (60 rad/s^2 in orientation) reach the motors as a few hundred rad/s^2 on these
# paths, about 0.6 rad/s a cycle at 500 Hz; a join that jumped would show tens of rad/s.
MAX_VELOCITY_STEP = 1.0


def figure(t):
    """A smooth motion a policy might plan: a tilted figure eight with some yaw."""
    w = 2 * math.pi / 2.0
    return (0.35 * math.sin(w * t), 0.25 * math.sin(2 * w * t), 0.3 * math.sin(0.5 * w * t))


def commands_per_motor(frames):
    """(t, position, velocity) of every operation-control frame the daemon sent, per motor."""
    out = {1: [], 2: [], 3: []}
    for f in frames:
        if f["type"] == 1 and kit.from_daemon(f) and f.get("kp", 0) > 0:
            out[f["motor"]].append((f["t"], f["position"], f["velocity"]))
    return out


def largest_velocity_step(frames):
    steps = []
    for motor, commands in commands_per_motor(frames).items():
        assert len(commands) > 100, "motor %d got %d commands" % (motor, len(commands))
        steps += [abs(b[2] - a[2]) for a, b in zip(commands, commands[1:])]
    return max(steps)


class StatusLog:
    """The daemon's status at its loop rate, in the background (a subscription)."""

    def __init__(self, socket, hz=500):
        self.rows = []
        self.subscription = bw.Client(socket, timeout=5.0).subscribe(hz)
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.stopping = False
        self.thread.start()

    def _run(self):
        for status in self.subscription:
            self.rows.append(status)
            if self.stopping:
                break

    def stop(self):
        self.stopping = True
        self.thread.join(timeout=10)
        self.subscription.close()
        return self.rows


def assert_followed_reference_continuous(rows, min_pairs, after_t0=float("-inf")):
    """The reference the loop followed, seen in status: between consecutive cycles (the guest's
    subscriber does not see every one) it moves no faster than 2.5 rad/s (the figure's own speed
    is below 1.6): a switch without the join would jump by what the chunks disagree on."""
    followed = [r for r in rows if r["state"] == "enabled" and r.get("trajectory") and
                r["trajectory"]["started"] and r["trajectory"]["t0"] > after_t0]
    pairs = [(a, b) for a, b in zip(followed, followed[1:])
             if b["loop"]["cycles"] == a["loop"]["cycles"] + 1]
    assert len(pairs) > min_pairs, "%d status rows, %d of consecutive cycles" % (len(followed),
                                                                                len(pairs))
    for a, b in pairs:
        jump = max(abs(y - x) for x, y in zip(a["rpy_target"], b["rpy_target"]))
        assert jump <= 2.5 * (b["t"] - a["t"]) + 1e-3, (
            "the followed reference jumps between %.4f and %.4f: %s -> %s (trajectories %s, %s)"
            % (a["t"], b["t"], a["rpy_target"], b["rpy_target"], a["trajectory"], b["trajectory"]))


def test_overlapping_policy_chunks_join_into_one_motion_on_the_bus(config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(*figure(0.0))
    log = StatusLog(c.socket)
    rng = random.Random(7)
    start = time.monotonic()

    def policy(now):
        # Planned from an observation at `now`, delivered after 0-40 ms of "inference": each
        # chunk starts in the past when it arrives, overlaps the last and reaches past the next.
        time.sleep(rng.uniform(0.0, 0.04))
        points = [(k / 50.0, figure(now - start + k / 50.0)) for k in range(51)]  # 1 s at 50 Hz
        return now, points

    sent = bw.send_chunks(w.client, policy, every=0.5, duration=6.0)
    time.sleep(1.2)  # the last chunk runs out
    rows = log.stop()
    s = w.assert_enabled()
    assert len(sent) >= 11, len(sent)
    assert all(chunk.reply["ok"] for chunk in sent)
    assert s["trajectory"] is not None and s["trajectory"]["points"] == 51, s["trajectory"]

    # The reference the loop followed, seen in status: continuous through every join (a switch
    # without the join would jump by what the chunks disagree on at that time).
    # From the second chunk on: the first takes over from the wrist at rest and, having started
    # in the past, joins its moving points within a few hundredths of a second.
    assert_followed_reference_continuous(rows, 100, after_t0=sent[0].t0)

    w.close()
    assert w.daemon.stop() == 0
    frames = bus.caught_up().frames()
    step = largest_velocity_step(frames)
    print("largest change of a motor's commanded velocity between two cycles: %.3f rad/s" % step)
    assert step <= MAX_VELOCITY_STEP, step
    kit.limit_check(c, bus)


def acceleration_changes_per_cycle(frames, period):
    """Per motor, the change of the commanded acceleration from one cycle's frame to the next
    (rad/s^2): the second difference of the commanded velocity over the loop's period. The
    daemon's step is at most one period however late a cycle is, so the frames' own sequence is
    the cycles'."""
    changes = []
    for motor, commands in commands_per_motor(frames).items():
        velocities = [v for _, _, v in commands]
        changes += [abs(c - 2 * b + a) / period
                    for a, b, c in zip(velocities, velocities[1:], velocities[2:])]
    return sorted(changes)


def test_a_30_hz_policy_streaming_chunks_ahead_is_never_refused_and_its_command_stays_smooth(
        config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(*figure(0.3))
    log = StatusLog(c.socket)
    rng = random.Random(11)
    start = time.monotonic()

    def policy(now):
        # A policy at 30 Hz: after 0-10 ms of inference, a 1 s chunk that starts 0.3 s ahead,
        # overlapping the last by 0.97 s and disagreeing with it by up to 2 mrad.
        time.sleep(rng.uniform(0.0, 0.01))
        t0 = now + 0.3
        bias = rng.uniform(-0.002, 0.002)
        points = [(k / 50.0, tuple(v + bias for v in figure(t0 - start + k / 50.0)))
                  for k in range(51)]
        return t0, points

    sent = []
    while time.monotonic() < start + 20.0:
        try:
            sent += bw.send_chunks(w.client, policy, every=1.0 / 30.0,
                                   duration=start + 20.0 - time.monotonic())
        except bw.RequestRefused as refused:
            # Never for lack of room; only a fault the kit can put down to a host stall (then
            # cleared, enabled again, and the stream goes on) stops the stream.
            assert "most trajectories" not in str(refused.reply), refused.reply
            status = w.status()
            assert status["state"] == "fault", (refused.reply, status["state"])
            w.assert_enabled(status)
    time.sleep(1.5)  # the last chunk runs out
    rows = log.stop()
    s = w.assert_enabled()
    assert len(sent) >= 400, len(sent)
    assert all(chunk.reply["ok"] for chunk in sent)
    assert s["trajectory"] is not None and s["trajectory"]["points"] == 51, s["trajectory"]

    assert_followed_reference_continuous(rows, 300)

    w.close()
    assert w.daemon.stop() == 0
    frames = bus.caught_up().frames()
    changes = acceleration_changes_per_cycle(frames, c.period)
    assert len(changes) > 20000, len(changes)
    p95, p99 = changes[int(0.95 * len(changes))], changes[int(0.99 * len(changes))]
    # Reported, not bounded: in the guest a cycle that wakes late has the target a little further
    # on than the shaper's one-period step, and the shaper catches up at its acceleration limit;
    # those catch-ups, not the joins (whose jerk the unit tests bound), make these figures.
    print("30 Hz chunks, %d sent: the command's change of acceleration per cycle, per motor: "
          "p95 %.2f, p99 %.2f, largest %.1f rad/s^2; the largest change of commanded velocity "
          "%.3f rad/s" % (len(sent), p95, p99, changes[-1], largest_velocity_step(frames)))
    assert largest_velocity_step(frames) <= MAX_VELOCITY_STEP
    kit.limit_check(c, bus)


def test_a_trajectory_through_points_outside_the_disk_keeps_every_bus_pose_inside(
        config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(0.0, 0.0, 0.0)
    # A spline through points on a 0.9 rad circle, and between points that cross the edge fast.
    points = [(0.05 * k, (0.9 * math.cos(k * 0.7), 0.9 * math.sin(k * 0.7), 0.0))
              for k in range(41)]
    reply = w.client.trajectory(points)
    assert reply["clamped"] is True, reply
    w.wait_status(lambda s: s["t"] > reply["t_end"] + 0.5, "the trajectory to end")
    s = w.assert_enabled()
    assert math.hypot(s["rpy_meas"][0], s["rpy_meas"][1]) < RADIUS
    w.close()
    assert w.daemon.stop() == 0
    assert kit.limit_check(c, bus) > 500


def circle_point(t, radius=0.68, period=1.0):
    phase = 2 * math.pi * t / period
    return (radius * math.cos(phase), radius * math.sin(phase), 0.0)


def test_the_one_second_circle_as_one_trajectory_runs_inside_the_limit_without_a_fault(
        config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(*circle_point(0.0))
    log = StatusLog(c.socket)
    # 6 turns at 200 points a second, one request; the wrist waits at the first point until t0.
    points = [(k / 200.0, circle_point(k / 200.0)) for k in range(6 * 200 + 1)]
    reply = w.client.trajectory(points, t0=time.monotonic() + 0.3)
    assert reply["points"] == len(points), reply
    w.wait_status(lambda s: s["t"] > reply["t_end"] + 0.3, "the circle to end", timeout=60)
    rows = log.stop()
    w.assert_enabled()
    # The figure the demo reports, printed here (not asserted: emulated drives, a shared host).
    steady = [r for r in rows if reply["t0"] + 1.0 <= r["t"] <= reply["t_end"] - 0.1]
    assert len(steady) > 500, len(steady)
    worst = max(max(abs(r["rpy_meas"][i] - circle_point(r["t"] - reply["t0"])[i]) for i in (0, 1))
                for r in steady)
    lagging = sum(1 for r in steady if r["trajectory"] and r["trajectory"]["lagging"])
    print("T = 1 s circle as one trajectory: worst |measured - commanded| %.4f rad over %d "
          "samples; %d samples lagging" % (worst, len(steady), lagging))
    w.close()
    assert w.daemon.stop() == 0
    kit.limit_check(c, bus)


def test_a_trajectory_is_refused_while_not_enabled(config, wrist):
    c = config()
    w = wrist(c, enable=False)
    with pytest.raises(bw.RequestRefused, match="only while enabled"):
        w.client.trajectory([(0.0, (0.1, 0.0, 0.0))])
    assert w.status()["trajectory"] is None
    w.close()


def raw_request(path, line):
    """One request line straight to the socket, its reply object."""
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
        sock.settimeout(10)
        sock.connect(path)
        sock.sendall((line + "\n").encode())
        return json.loads(sock.makefile("r").readline())


def test_bad_points_are_refused_and_the_trajectory_followed_goes_on(config, wrist):
    c = config()
    w = wrist(c)
    good = w.client.trajectory([(0.0, (0.0, 0.0, 0.0)), (5.0, (0.3, 0.0, 0.0))])
    w.wait_status(lambda s: s["trajectory"] and s["trajectory"]["started"], "the trajectory")
    # Straight to the socket: the shipped client refuses these before sending.
    for bad in ('{"cmd":"trajectory","points":[{"t":0.2,"rpy":[0,0,0]},{"t":0.1,"rpy":[0,0,0]}]}',
                '{"cmd":"trajectory","points":[{"t":0,"rpy":[0,1e999,0]}]}',
                '{"cmd":"trajectory","points":[]}'):
        reply = raw_request(c.socket, bad)
        assert reply["ok"] is False and reply["code"] in ("bad_field", "number_overflow"), reply
    s = w.wait_status(lambda s: s["t"] > good["t0"] + 2.0, "the trajectory to go on")
    assert s["trajectory"]["t0"] == good["t0"] and s["trajectory"]["points"] == 2, s["trajectory"]
    assert 0.1 < s["rpy_cmd"][0] < 0.2, s["rpy_cmd"]  # 0.3 * 2/5 = 0.12 on the way
    w.close()


def test_a_set_ends_the_trajectory(config, wrist):
    c = config()
    w = wrist(c)
    w.client.trajectory([(0.0, (0.0, 0.0, 0.0)), (10.0, (0.5, 0.0, 0.0))])
    w.wait_status(lambda s: s["trajectory"] and s["trajectory"]["started"], "the trajectory")
    w.set(-0.2, 0.1, 0.0)
    s = w.wait_status(lambda s: s["trajectory"] is None, "the trajectory to end")
    w.wait_status(lambda s: abs(s["rpy_cmd"][0] + 0.2) < 1e-9, "the set pose, held")
    w.close()
