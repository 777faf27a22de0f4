"""The emulator's platform load (bytewrist-emu --load platform) against the daemon: gravity pulls
on the motors, and the daemon's motor control law holds the pose against it."""

import json
import math

import bytewrist_kit as kit
import independent_fk

# A heavier tool than the emulator's default, given explicitly: the model below computes the same.
MASS = 0.5                 # kg
COM = (0.0, 0.0, 0.04)     # m, platform frame
# m/s², base frame: a wrist hanging from its mount, the tool below the ball centre. Home is then a
# stable rest without stiction; upright it is not, and a drive in reset lets the platform fall.
GRAVITY = (0.0, 0.0, 9.81)
LOAD_ARGS = ["--load", "platform", "--load-mass", str(MASS), "--load-com", "%g,%g,%g" % COM,
             "--gravity", "%g,%g,%g" % GRAVITY,
             "--coulomb", "0"]  # no stiction: at rest the drive's torque balances gravity's alone
# At rest the drive's torque is -tau_g up to the status frame's torque step (11 N·m over 16 bits)
# and the damping (kd 0.4 N·m·s/rad) of what speed is left below the velocity field's step
# (100 rad/s over 16 bits), the rest condition below.
VELOCITY_STEP = 100.0 / 65535
TORQUE_TOLERANCE = 11.0 / 65535 + 0.4 * 2 * VELOCITY_STEP


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def gravity_torque(config, theta, rpy):
    """tau_g = J^T (R c x m g) at the measured pose, J the motor-rate Jacobian: bytewristctl's
    d(omega)/d(theta) times d(theta)/d(q), the nested stages' lower triangle of ones."""
    assert config.data["actuation"]["matrix"] == [[1, 0, 0], [-1, 1, 0], [0, -1, 1]]
    assert [m["direction"] for m in config.data["motors"]] == [1, 1, 1]
    omega = json.loads(kit.ctl("jacobian", *theta, "--json", "--config", config.path,
                               check=True).stdout)["omega"]
    lower_ones = ((1, 0, 0), (1, 1, 0), (1, 1, 1))
    j = [[sum(omega[r][k] * lower_ones[k][c] for k in range(3)) for c in range(3)]
         for r in range(3)]
    r = independent_fk.rotation(*rpy)
    centre = [sum(r[i][k] * COM[k] for k in range(3)) for i in range(3)]
    moment = cross(centre, [MASS * g for g in GRAVITY])
    return [sum(j[k][c] * moment[k] for k in range(3)) for c in range(3)]


def test_the_daemon_holds_a_pose_under_gravity_with_the_motors_carrying_the_models_torque(
        config, bus, wrist):
    c = config()
    w = wrist(c, emu_args=LOAD_ARGS)
    assert "platform load: mass 0.5 kg" in w.emulator.log_text()
    target = [0.35, -0.45, 0.3]  # tilt 0.57 rad
    w.move_to(*target, tolerance=0.02)
    s = w.wait_status(lambda s: all(abs(m["velocity"]) <= VELOCITY_STEP for m in s["motors"]),
                      "the wrist to come to rest")
    assert kit.pose_error(s["rpy_meas"], target) < 0.02, s["rpy_meas"]
    expected = gravity_torque(c, s["theta_meas"], s["rpy_meas"])
    measured = [m["torque"] for m in s["motors"]]
    print("gravity's torque (model) %s N·m, the motors' %s N·m" % (
        ["%.4f" % t for t in expected], ["%.4f" % t for t in measured]))
    assert max(abs(t) for t in expected) > 0.03
    for motor, (tau, tau_g) in enumerate(zip(measured, expected), start=1):
        assert abs(tau + tau_g) < TORQUE_TOLERANCE, (
            "motor %d carries %.4f N·m, gravity's torque is %.4f N·m" % (motor, tau, tau_g))
    w.assert_enabled()
    # Still there a second later: the pose does not creep.
    rested = s["t"]
    s = w.wait_status(lambda s: s["t"] > rested + 1.0, "a second more")
    assert kit.pose_error(s["rpy_meas"], target) < 0.02, s["rpy_meas"]


def test_a_wrist_enabled_where_gravity_tilted_it_past_the_limit_is_brought_back_inside(
        config, bus, wrist):
    """Mounted sideways, a limp wrist (drives in reset, before enable) falls until friction holds
    it, here just past the workspace limit. Enabled there, the daemon brings it back in to the
    setpoint: every frame's pose on the bus no further out than where it rested (and a step),
    never held out there."""
    c = config()
    sideways = ["--load", "platform", "--gravity", "-9.81,0,0"]
    w = wrist(c, emu_args=sideways, enable=False)
    s = w.wait_status(lambda s: all(abs(m["velocity"]) <= VELOCITY_STEP for m in s["motors"]),
                      "the limp wrist to come to rest")
    rested = math.hypot(s["rpy_meas"][0], s["rpy_meas"][1])
    print("the limp wrist rests at tilt %.4f rad" % rested)
    assert rested > 0.7, "the wrist came to rest inside the limit (tilt %.4f): nothing to prove" % (
        rested)
    w.enable()
    target = [0.2, -0.3, 0.0]
    w.move_to(*target, tolerance=0.02)
    w.assert_enabled()
    # kRecoveryTiltStep (0.005) beyond the rest, and what the measured pose's rounding adds.
    assert kit.limit_check(c, bus, radius=rested + 0.0055) > 0
