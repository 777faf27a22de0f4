"""The safety edges on the bus: every bus state inside the workspace limit while the daemon itself
is stalled mid-motion (each frame's mix of new and old positions checked), and a client that keeps
turning one way stopped at the yaw range without a fault."""

import math
import os
import signal
import subprocess
import time

import bytewrist_kit as kit

YAW_LIMIT = 6.283185  # the shipped workspace.yaw_limit: one turn


def test_every_bus_state_stays_inside_the_limit_while_the_daemon_stalls_mid_circle(
        config, bus, wrist):
    c = config()
    w = wrist(c)
    circle = subprocess.Popen([kit.CTL, "circle", "--socket", c.socket, "--period", "1",
                               "--cycles", "6", "--approach", "1"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    # Stalls of the daemon's whole process at the clamp radius, shorter than the motors'
    # canTimeout (0.1 s): after each the loop goes on from where it was, one period a cycle.
    commanded = []
    for _ in range(5):
        os.kill(w.daemon.pid, signal.SIGSTOP)
        time.sleep(0.05)
        os.kill(w.daemon.pid, signal.SIGCONT)
        time.sleep(0.5)
        commanded.append(w.status()["rpy_cmd"])
    assert circle.wait(timeout=60) == 0, "the circle failed: %s" % circle.stderr.read()
    # Stalled while going round at the clamp radius, not at rest: every sample out there, and
    # the samples at different places on the circle.
    tilts = [math.hypot(r, p) for r, p, _ in commanded]
    angles = [math.atan2(p, r) for r, p, _ in commanded]
    spread = max(abs(math.remainder(a - b, 2 * math.pi)) for a in angles for b in angles)
    assert min(tilts) > 0.6 and spread > 0.5, (
        "the wrist was not going round the circle when stalled: %s" % commanded)
    s = w.status()
    print("stalls the daemon saw: %d, the longest %.1f ms" % (s["loop"]["stalls"],
                                                              s["loop"]["longest_stall_ms"]))
    assert s["loop"]["stalls"] >= 5, s["loop"]
    w.assert_enabled(s)
    w.close()
    assert w.daemon.stop() == 0
    # After every single frame: the pose the motors are commanded to, mixes included; this one
    # capture of the run also solved by an FK that shares no code with the daemon's.
    assert kit.limit_check(c, bus, cross_check=True) > 3000


def test_a_client_that_keeps_turning_one_way_is_stopped_at_the_yaw_limit_without_a_fault(
        config, wrist):
    c = config()
    w = wrist(c)
    clamped = []
    # Teleop that keeps turning: each setpoint 0.5 rad further on (sent wrapped into (-pi, pi]),
    # until it asks for 8 rad: an orientation 1.7 rad past the limit, the short way on from it.
    for k in range(1, 17):
        yaw = math.remainder(0.5 * k, 2 * math.pi)
        reply = w.set(0.0, 0.0, yaw)
        clamped.append(reply["clamped"])
        w.wait_status(lambda s: abs(s["rpy_cmd"][2] - min(0.5 * k, YAW_LIMIT)) < 0.02,
                      "the wrist to turn to %.2f" % min(0.5 * k, YAW_LIMIT), timeout=30)
    s = w.wait_status(lambda s: abs(s["rpy_cmd"][2] - YAW_LIMIT) < 1e-6, "the wrist at the limit")
    w.assert_enabled(s)
    time.sleep(0.5)
    s = w.assert_enabled()
    assert abs(s["rpy_cmd"][2] - YAW_LIMIT) < 1e-6, s["rpy_cmd"]  # held there
    assert s["rpy_meas"][2] <= YAW_LIMIT + 0.02, s["rpy_meas"]
    # The replies said so from the setpoint past the limit on (0.5 * 13 = 6.5 > 2 pi).
    assert clamped[:12] == [False] * 12 and all(clamped[12:]), clamped
    w.close()
