"""A motor across the end of its 16-bit position field (±4π), with the real emulator on the bus: the
drive's report wraps, the daemon follows the motor's turns (its status shows the multi-turn
position) and the wrist does not fault."""

import os

import yaml

import bytewrist_kit as kit

NEAR_FOUR_PI = 12.45  # motor 1's zero offset: the wrist at home puts it 0.12 rad below +4π
FIELD_END = 12.57     # the RS05's position field covers ±12.57 rad and wraps beyond
PUSH_TO = 12.9        # beyond the field: the drive reports about -12.24 rad


def motors_with_motor_1_near_four_pi():
    with open(os.path.join(kit.SRC, "config", "bytewrist.yaml")) as f:
        motors = yaml.safe_load(f)["motors"]
    motors[0]["zero_offset"] = NEAR_FOUR_PI
    return motors


def test_a_motor_pushed_past_four_pi_stays_continuous_while_the_hold_drives_it_back(
        config, bus, wrist):
    # A yaw range that keeps motor 1 inside its position range from so near its end.
    c = config(motors=motors_with_motor_1_near_four_pi(), workspace={"yaw_limit": 0.1})
    w = wrist(c, inject=["position 1 %g" % NEAR_FOUR_PI])
    start = w.assert_enabled()["motors"][0]["position"]
    assert abs(start - NEAR_FOUR_PI) < 0.01, start

    mark = bus.mark()
    positions = []
    with w.client.subscribe(hz=250) as statuses:
        first = next(statuses)  # streaming before the push
        positions.append(first["motors"][0]["position"])
        # The emulator moves the shaft across the wrap; the daemon's hold (12.45) drives it back.
        w.emulator.inject("position 1 %g" % PUSH_TO)
        for _ in range(375):  # 1.5 s of the daemon's status, every 4 ms
            s = w.checked(next(statuses))
            assert s["state"] == "enabled", "state %s, fault %s" % (s["state"], s["fault"])
            positions.append(s["motors"][0]["position"])
    steps = [abs(b - a) for a, b in zip(positions, positions[1:])]
    print("motor 1 measured: from %.4f, farthest %.4f, back to %.4f; largest step %.4f rad" % (
        positions[0], max(positions), positions[-1], max(steps)))
    assert min(positions) > 12.0, "the status showed the wrapped report: %.4f" % min(positions)
    assert max(positions) > FIELD_END, "never beyond the field: %.4f" % max(positions)
    assert max(steps) <= PUSH_TO - NEAR_FOUR_PI + 0.01, max(steps)
    assert abs(positions[-1] - NEAR_FOUR_PI) < 0.02, positions[-1]

    # On the bus: motor 1's reports wrapped to the bottom of the field and came back, and every
    # command the daemon sent it stayed inside the field, near the hold.
    frames = bus.frames(mark)
    reported = [f["position"] for f in frames if f.get("motor") == 1 and kit.is_status(f)]
    commanded = [f["position"] for f in frames if f.get("motor") == 1 and f["type"] == 1
                 and kit.from_daemon(f)]
    wrapped = [p for p in reported if p < -12.0]
    print("motor 1 on the bus: %d reports, %d of them wrapped (lowest %.4f); %d commands in "
          "[%.4f, %.4f]" % (len(reported), len(wrapped), min(reported), len(commanded),
                            min(commanded), max(commanded)))
    assert wrapped, "no wrapped report of motor 1 in the capture"
    assert abs(reported[-1] - NEAR_FOUR_PI) < 0.02, reported[-1]
    assert commanded and all(abs(p - NEAR_FOUR_PI) < 0.01 for p in commanded), (
        min(commanded), max(commanded))
    assert w.assert_enabled()["fault"] is None
    kit.limit_check(c, bus)
