"""bytewrist_client against the real bytewristd (started by tests/vcan/python_client.sh on vcan with
emulated motors). The tests run in order on one daemon: each leaves it as the next expects."""

import math
import os
import sys
import time
import unittest

sys.path.insert(0, os.path.join(os.environ.get("SRC", "."), "python"))
import bytewrist_client as bw  # noqa: E402

SOCKET = sys.argv.pop(1) if len(sys.argv) > 1 else bw.DEFAULT_SOCKET
TOLERANCE = 0.02  # rad: the measured pose is this close to the target once converged
POLLS = 1500  # status polls of 0.02 s at most (30 s) while waiting for a state or a pose


def wait_for(condition, client):
    """Polls status until condition(status) holds; returns that status, or the last one seen."""
    status = None
    for _ in range(POLLS):
        status = client.status()
        if condition(status):
            return status
        time.sleep(0.02)
    return status


def connect_when_up():
    for _ in range(POLLS):
        try:
            return bw.connect(SOCKET)
        except bw.DaemonUnreachable:
            time.sleep(0.02)
    return bw.connect(SOCKET)


class ClientDrivesTheDaemon(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.wrist = connect_when_up()

    @classmethod
    def tearDownClass(cls):
        cls.wrist.close()

    def test_1_the_daemon_becomes_ready_with_the_wrist_at_home(self):
        status = wait_for(lambda s: s["state"] == "ready", self.wrist)
        self.assertEqual(status["state"], "ready", status)
        self.assertIsNone(status["fault"])
        self.assertEqual([m["id"] for m in status["motors"]], [1, 2, 3])
        for value in status["rpy_meas"]:
            self.assertLess(abs(value), TOLERANCE, status["rpy_meas"])

    def test_2_enable_reaches_the_enabled_state(self):
        self.wrist.enable()
        status = wait_for(lambda s: s["state"] == "enabled", self.wrist)
        self.assertEqual(status["state"], "enabled", status)

    def test_3_a_setpoint_is_accepted_unclamped_and_the_measured_pose_converges_to_it(self):
        target = [0.1, 0.2, -0.3]
        reply = self.wrist.set(*target)
        self.assertIs(reply["clamped"], False, reply)
        status = wait_for(lambda s: max(abs(m - t) for m, t in zip(s["rpy_meas"], target))
                          < TOLERANCE, self.wrist)
        self.assertLess(max(abs(m - t) for m, t in zip(status["rpy_meas"], target)), TOLERANCE,
                        status["rpy_meas"])

    def test_4_subscribe_streams_status_objects_while_this_connection_stays_usable(self):
        with self.wrist.subscribe(hz=50) as statuses:
            received = [next(statuses) for _ in range(5)]
            self.assertEqual(self.wrist.status()["state"], "enabled")
        self.assertTrue(all(s["state"] == "enabled" for s in received))
        times = [s["t"] for s in received]
        self.assertEqual(times, sorted(times))

    def test_5_a_setpoint_beyond_the_workspace_is_clamped_onto_the_limit(self):
        reply = self.wrist.set(0.0, 0.9, 0.0)
        self.assertIs(reply["clamped"], True, reply)
        self.assertLessEqual(math.hypot(reply["rpy"][0], reply["rpy"][1]), 0.7)

    def test_6_an_unknown_command_is_refused_with_its_reason(self):
        with self.assertRaises(bw.RequestRefused) as refused:
            self.wrist.request({"cmd": "launch"})
        self.assertEqual(refused.exception.reply.get("code"), "unknown_command")

    def test_7_disable_returns_to_ready(self):
        self.wrist.set(0.0, 0.0, 0.0)
        self.wrist.disable()
        status = wait_for(lambda s: s["state"] == "ready", self.wrist)
        self.assertEqual(status["state"], "ready", status)


if __name__ == "__main__":
    unittest.main(verbosity=2)
