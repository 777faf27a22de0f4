"""A set's time-to-live on the bus: when no newer setpoint comes within it (a client that froze,
a link that dropped), the wrist comes to rest short of the setpoint, still enabled, and status
says setpoint_expired; a new set moves it again. `bytewristctl circle --mode stream` sends one."""

import math
import signal

import bytewrist_kit as kit

TARGET = (0.0, 0.5, 0.0)
TTL = 0.05
# Low limits, so that the rest stays far from the target whatever the host does: from rest, even
# 0.4 s of motion before the loop sees the ttl run out (a stall of the socket thread or the loop),
# braking after it included, covers at most 0.4 rad at 1 rad/s and 4 rad/s^2.
LIMITS = {"max_velocity": 1.0, "max_acceleration": 4.0}
SHORT_OF = 0.45  # rad of pitch: the rest is below this, the target at 0.5


def at_rest(w, what, extra=lambda s: True):
    """The first status whose commanded pose is unchanged, and measured pose within 3 mrad, since
    one at least 0.2 s older (and `extra` holds)."""
    looks = []

    def still(s):
        looks.append(s)
        older = [p for p in looks if s["t"] - p["t"] >= 0.2]
        return (older and extra(s)
                and kit.pose_error(s["rpy_cmd"], older[-1]["rpy_cmd"]) < 1e-9
                and kit.pose_error(s["rpy_meas"], older[-1]["rpy_meas"]) < 0.003)
    return w.wait_status(still, what)


def unless_stalled(w, scenario):
    """scenario(stalled), again after a host stall's fault the kit cleared (that re-enables the
    wrist, which then holds its pose: what the scenario set up is gone). stalled() says whether
    one came during this try: the scenario's waits end on it."""
    for _ in range(w.MAX_STALLS + 1):
        stalls = len(w.stalls)
        result = scenario(lambda: len(w.stalls) > stalls)
        if len(w.stalls) == stalls:
            return result
    raise AssertionError("every try of the scenario met a host stall: %s" % w.stalls)


def test_a_set_whose_ttl_runs_out_has_the_wrist_rest_short_of_it_until_a_new_set(config, wrist):
    c = config(limits=LIMITS)
    w = wrist(c)
    start = w.status()
    assert abs(start["rpy_cmd"][1]) < 0.05, start["rpy_cmd"]

    def expire(stalled):
        reply = w.client.set(*TARGET, ttl=TTL)
        assert reply["rpy"] == list(TARGET), reply
        return at_rest(w, "the wrist at rest after the ttl ran out",
                       lambda s: s["setpoint_expired"] or stalled())
    s = unless_stalled(w, expire)
    assert s["state"] == "enabled" and s["fault"] is None, (s["state"], s["fault"])
    assert s["rpy_setpoint"] == list(TARGET), s["rpy_setpoint"]
    assert s["rpy_cmd"][1] < SHORT_OF, s["rpy_cmd"]
    assert s["rpy_meas"][1] < SHORT_OF + 0.03, s["rpy_meas"]
    # It rests where the command braked to, and stays there.
    assert kit.pose_error(s["rpy_goal"], s["rpy_cmd"]) < 1e-3, (s["rpy_goal"], s["rpy_cmd"])
    later = w.wait_status(lambda later: later["t"] >= s["t"] + 0.5, "a status 0.5 s later")
    assert later["setpoint_expired"] and later["state"] == "enabled", later
    assert kit.pose_error(later["rpy_cmd"], s["rpy_cmd"]) < 1e-9, (later["rpy_cmd"], s["rpy_cmd"])
    kit.wait_until(lambda: "setpoint expired: no newer setpoint within its ttl"
                   in w.daemon.log_text(), "the daemon's line about the expiry")
    print("ttl %.3f s ran out: at rest at pitch %.4f rad (commanded %.4f), target %.1f" % (
        TTL, s["rpy_meas"][1], s["rpy_cmd"][1], TARGET[1]))

    # The same set without a ttl: the wrist goes on and reaches it (the ttl was what stopped it).
    _, reached = w.move_to(*TARGET)
    assert reached["setpoint_expired"] is False, reached
    assert reached["state"] == "enabled" and reached["fault"] is None, reached
    assert w.daemon.stop() == 0


def test_a_circle_stream_that_freezes_has_the_wrist_rest_on_its_way(config, workdir, wrist):
    c = config()  # the shipped limits: between the late sets of a loaded host it catches up fast
    w = wrist(c)

    def freeze_mid_circle(stalled):
        stream = kit.Process([kit.CTL, "circle", "--mode", "stream", "--radius", "0.3",
                              "--period", "2", "--cycles", "20", "--approach", "1",
                              "--socket", c.socket], workdir.file("circle.log"))
        try:
            # (A stall's fault ends the stream: the daemon refuses its next set.) A loaded host
            # may take seconds to start the verb.
            w.wait_status(lambda s: math.hypot(*s["rpy_cmd"][:2]) > 0.2 or stalled(),
                          "the wrist on the circle", timeout=120)
            if stalled():
                return None
            stream.send_signal(signal.SIGSTOP)  # a client that froze mid-stream
            return at_rest(w, "the wrist at rest after the stream froze",
                           lambda s: s["setpoint_expired"] or stalled())
        finally:
            stream.send_signal(signal.SIGKILL)  # stopped, it would not see a SIGTERM
            stream.kill()
    s = unless_stalled(w, freeze_mid_circle)
    assert s["state"] == "enabled" and s["fault"] is None, (s["state"], s["fault"])
    # At rest on its way, near the circle: braking at 60 rad/s^2 from the circle's 0.94 rad/s (or
    # the glide's faster speed onto it) takes a few centimetres of a radian.
    assert math.hypot(*s["rpy_cmd"][:2]) < 0.3 + 0.05, s["rpy_cmd"]
    print("the stream froze on the circle: at rest at %s" % ["%.4f" % v for v in s["rpy_meas"]])
    assert w.daemon.stop() == 0
