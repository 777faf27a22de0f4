"""Following error on the bus: a motor that does not follow its commands (a jammed linkage, in the
emulator `jam ID`) latches following_error once it has stayed out of limits.following_window for
limits.following_time, timed on the capture: from the first cycle whose command to it and its
reported position are further apart than the window to the daemon's first reaction frame."""

import bytewrist_kit as kit

# A host stall between the two ends may delay the reaction by up to this much (s) on top.
STALL_SLACK = 0.25


def out_of_window_and_reaction(frames, motor, window):
    command = reported = None
    out = None
    for f in frames:
        if f.get("motor") != motor and not kit.is_reaction(f):
            continue
        if out is not None and kit.is_reaction(f):
            return out, f["t"]
        if f["type"] == 1 and kit.from_daemon(f) and f.get("kp", 0) > 0:
            command = f["position"]
        elif f.get("name") == "feedback" and f.get("motor") == motor:
            reported = f["position"]
        if out is None and command is not None and reported is not None and \
                abs(command - reported) > window:
            out = f["t"]
    return out, None


def test_a_jammed_motor_latches_following_error_after_the_configured_time(config, bus, wrist):
    c = config()
    window = c.data["limits"]["following_window"]
    time_out = c.data["limits"]["following_time"]
    w = wrist(c)
    w.expect_faults = ("following_error",)
    mark = bus.mark()
    w.emulator.inject("jam 2")
    w.set(0.45, 0.4, 0.0)  # tilts the wrist: every stage turns, motor 2 by more than the window
    s = w.wait_state("fault")
    assert s["fault"].startswith("following_error: motor 2 (id 2): "), s["fault"]
    assert "rad from its command for longer than limits.following_time" in s["fault"]
    out, reaction = out_of_window_and_reaction(bus.caught_up().frames(mark), 2, window)
    assert out is not None, "motor 2's command never left its window on the bus"
    assert reaction is not None, "no damping or stop frame after motor 2 left its window"
    took = reaction - out
    print("following_error: %.3f s after motor 2 left its %.2f rad window (following_time %.2f s)"
          % (took, window, time_out))
    assert time_out - 0.01 <= took <= time_out + STALL_SLACK, took


def test_a_wrist_moving_at_its_rate_limit_stays_within_the_following_window(config, wrist):
    c = config()
    w = wrist(c)
    for pose in ((0.6, 0.0, 0.0), (-0.6, 0.0, 0.0), (0.0, 0.6, 1.0), (0.0, -0.6, -1.0)):
        w.move_to(*pose, tolerance=0.05)
    w.assert_enabled()
