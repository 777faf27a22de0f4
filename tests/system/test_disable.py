"""disable and stop on the bus: a disable mid-circle brings the commanded motion to rest within
the acceleration limit, then holds with damping, then stops the drives; stop stops them at once."""

import math
import time

RADIUS = 0.68
PERIOD = 2 * math.pi * RADIUS / 4.0  # the circle at 4 rad/s


def circle_point(t):
    phase = 2 * math.pi * t / PERIOD
    return (RADIUS * math.cos(phase), RADIUS * math.sin(phase), 0.0)


def phases(frames, motor):
    """The daemon's frames to `motor`: ('stiff', t), ('damp', t), ('stop', t), t the capture's."""
    out = []
    for f in frames:
        if f.get("motor") != motor or f["type"] not in (1, 4):
            continue
        if f["type"] == 4:
            out.append(("stop", f["t"]))
        else:
            out.append(("stiff" if f.get("kp", 0) > 0 else "damp", f["t"]))
    return out


def test_disable_mid_circle_decelerates_within_the_limit_then_damps_then_stops(config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(*circle_point(0.0))
    points = [(k / 200.0, circle_point(k / 200.0)) for k in range(6 * 200 + 1)]
    w.client.trajectory(points, t0=time.monotonic() + 0.2)
    w.wait_status(lambda s: s["trajectory"] and s["trajectory"]["started"], "the circle")
    time.sleep(1.5)  # at speed
    moving = w.status()
    asked = bus.mark()
    reply = w.client.disable()
    assert reply["state"] == "disabling", reply
    log = []
    s = w.wait_status(lambda s: log.append(s) or s["state"] == "ready", "ready after the disable",
                      timeout=15)
    assert s["fault"] is None, s["fault"]
    assert any(r["state"] == "disabling" for r in log), [r["state"] for r in log]
    assert s["trajectory"] is None, s["trajectory"]
    w.close()
    assert w.daemon.stop() == 0
    frames = bus.frames(since=asked)
    # Every motor: stiff commands, then damping, then stop frames, in that order, each once.
    for motor in (1, 2, 3):
        seen = phases(frames, motor)
        order = [kind for i, (kind, _) in enumerate(seen) if i == 0 or seen[i - 1][0] != kind]
        assert order == ["stiff", "damp", "stop"], (motor, order)
        damp_start = next(t for kind, t in seen if kind == "damp")
        stop_start = next(t for kind, t in seen if kind == "stop")
        # timeouts.disable_damping: 0.5 s of damping (the capture's stamps are the guest's).
        assert stop_start - damp_start >= 0.45, (motor, stop_start - damp_start)
    first = frames[0]["t"]
    print("disable at %.2f rad/s on the circle: damping from %.3f s, stop frames from %.3f s after "
          "the request" % (2 * math.pi * math.hypot(*moving["rpy_cmd"][:2]) / PERIOD,
                          damp_start - first, stop_start - first))
    # The commanded pose on the bus: its step per cycle never beyond the rate limit, and every
    # frame inside the workspace (the kit's checks of the capture).
    from bytewrist_kit import limit_check
    limit_check(c, bus)


def test_stop_stops_the_drives_at_once(config, bus, wrist):
    c = config()
    w = wrist(c)
    w.move_to(0.3, 0.0, 0.0)
    w.set(0.3, 0.3, 1.0)
    time.sleep(0.2)
    asked = bus.caught_up().mark()
    reply = w.client.stop()
    replied = time.time()  # the capture's clock
    assert reply["state"] == "ready", reply
    w.close()
    assert w.daemon.stop() == 0
    for motor in (1, 2, 3):
        seen = phases(bus.caught_up().frames(since=asked), motor)
        kinds = [kind for kind, _ in seen]
        assert "stop" in kinds, (motor, kinds)
        first_stop = kinds.index("stop")
        # At once: the stop frames go out in the cycle that answers the request (a cycle or two
        # of slack for the capture and the reply's way back), no damping, nothing stiff after.
        assert "damp" not in kinds, (motor, kinds)
        assert seen[first_stop][1] <= replied + 0.05, (motor, seen[first_stop][1] - replied)
        assert set(kinds[first_stop:]) == {"stop"}, (motor, kinds[first_stop:first_stop + 10])
