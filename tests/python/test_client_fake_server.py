"""bytewrist_client against a tiny fake daemon: a Unix socket server in a thread that records each
request line and answers with the replies a test scripts for it."""

import asyncio
import json
import os
import socket
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.join(os.environ.get("SRC", "."), "python"))
import bytewrist_client as bw  # noqa: E402
import bytewrist.protocol as protocol  # noqa: E402


class FakeDaemon:
    """Accepts connections; for each request line, sends the next scripted reply: bytes, a list of
    byte chunks, or None to hang up."""

    def __init__(self, replies, tcp=False):
        self.replies = list(replies)
        self.requests = []
        self.lines = []
        self.connections = 0
        self.dir = tempfile.TemporaryDirectory()
        if tcp:  # a TCP forward of the socket: path is (host, port)
            self.server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            self.server.bind(("127.0.0.1", 0))
            self.path = self.server.getsockname()
        else:
            self.path = os.path.join(self.dir.name, "fake.sock")
            self.server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self.server.bind(self.path)
        self.server.listen(4)
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.server.accept()
            except OSError:
                return
            self.connections += 1
            threading.Thread(target=self._answer, args=(conn,), daemon=True).start()

    def _answer(self, conn):
        with conn:
            buffer = b""
            while True:
                try:
                    chunk = conn.recv(4096)
                except OSError:
                    return
                if not chunk:
                    return
                buffer += chunk
                while b"\n" in buffer:
                    line, buffer = buffer.split(b"\n", 1)
                    self.lines.append(line)
                    self.requests.append(json.loads(line))
                    if not self.replies:
                        return
                    reply = self.replies.pop(0)
                    if reply is None:
                        return  # hang up instead of answering
                    # A list is sent chunk by chunk, a pause between, to split a reply across reads.
                    chunks = reply if isinstance(reply, list) else [reply]
                    try:
                        for i, chunk in enumerate(chunks):
                            if i:
                                time.sleep(0.05)
                            conn.sendall(chunk)
                    except OSError:
                        return

    def close(self):
        self.server.close()
        self.dir.cleanup()


def line(obj):
    return (json.dumps(obj) + "\n").encode()


STATUS = {"ok": True, "state": "ready", "rpy_cmd": [0, 0, 0], "rpy_meas": [0, 0, 0], "fault": None}


class ClientAgainstFakeDaemon(unittest.TestCase):
    def daemon(self, *replies):
        fake = FakeDaemon(replies)
        self.addCleanup(fake.close)
        return fake

    def test_status_returns_the_daemons_status_object(self):
        fake = self.daemon(line(STATUS))
        with bw.connect(fake.path) as wrist:
            self.assertEqual(wrist.status()["state"], "ready")
        self.assertEqual(fake.requests, [{"cmd": "status"}])

    def test_set_sends_the_pose_as_an_rpy_array(self):
        fake = self.daemon(line({"ok": True}))
        with bw.connect(fake.path) as wrist:
            wrist.set(-0.2, 0.5, 1)
        self.assertEqual(fake.requests, [{"cmd": "set", "rpy": [-0.2, 0.5, 1.0]}])

    def test_set_sends_a_ttl_only_when_given(self):
        fake = self.daemon(line({"ok": True}), line({"ok": True}))
        with bw.connect(fake.path) as wrist:
            wrist.set(0.0, 0.1, 0.0, ttl=0.05)
            wrist.set(0.0, 0.2, 0.0)
        self.assertEqual(fake.requests, [{"cmd": "set", "rpy": [0.0, 0.1, 0.0], "ttl": 0.05},
                                         {"cmd": "set", "rpy": [0.0, 0.2, 0.0]}])

    def test_a_ttl_the_daemon_would_refuse_raises_value_error_before_anything_is_sent(self):
        fake = self.daemon(line({"ok": True}))
        with bw.connect(fake.path) as wrist:
            for ttl in (0, -0.1, bw.MAX_SETPOINT_TTL + 1, float("nan"), float("inf"), "0.1"):
                with self.assertRaises(ValueError):
                    wrist.set(0.0, 0.1, 0.0, ttl=ttl)
            wrist.status()
        self.assertEqual(fake.requests, [{"cmd": "status"}])

    def test_enable_disable_and_clear_fault_send_their_commands_in_order(self):
        fake = self.daemon(line({"ok": True}), line({"ok": True}), line({"ok": True}))
        with bw.connect(fake.path) as wrist:
            wrist.enable()
            wrist.disable()
            wrist.clear_fault()
        self.assertEqual([r["cmd"] for r in fake.requests], ["enable", "disable", "clear_fault"])

    def test_a_refused_request_raises_request_refused_with_the_daemons_reason(self):
        fake = self.daemon(line({"ok": False, "error": "fault latched: motor 2 silent"}))
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(bw.RequestRefused) as refused:
                wrist.enable()
        self.assertEqual(refused.exception.error, "fault latched: motor 2 silent")
        self.assertEqual(refused.exception.reply["ok"], False)

    def test_a_reply_that_is_not_json_raises_protocol_error(self):
        fake = self.daemon(b"this is not json\n")
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(bw.ProtocolError):
                wrist.status()

    def test_a_reply_without_a_boolean_ok_raises_protocol_error(self):
        fake = self.daemon(line({"state": "ready"}))
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(bw.ProtocolError):
                wrist.status()

    def test_a_reply_that_is_a_json_array_raises_protocol_error(self):
        fake = self.daemon(b"[1, 2, 3]\n")
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(bw.ProtocolError):
                wrist.status()

    def test_connecting_where_no_daemon_listens_raises_daemon_unreachable(self):
        with tempfile.TemporaryDirectory() as empty:
            with self.assertRaises(bw.DaemonUnreachable):
                bw.connect(os.path.join(empty, "nobody.sock"))

    def test_a_daemon_hanging_up_before_replying_raises_daemon_unreachable(self):
        fake = self.daemon(None)
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(bw.DaemonUnreachable):
                wrist.status()

    def test_a_daemon_that_never_replies_raises_daemon_unreachable_after_the_timeout(self):
        fake = self.daemon(b"")  # answers nothing, keeps the connection open
        with bw.connect(fake.path, timeout=0.2) as wrist:
            with self.assertRaises(bw.DaemonUnreachable):
                wrist.status()

    def test_a_non_finite_setpoint_is_refused_before_anything_is_sent(self):
        fake = self.daemon(line({"ok": True}))
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(ValueError):
                wrist.set(float("nan"), 0.0, 0.0)
            with self.assertRaises(ValueError):
                wrist.set(0.0, float("inf"), 0.0)
            wrist.status()
        self.assertEqual(fake.requests, [{"cmd": "status"}])

    def test_replies_split_across_reads_and_joined_in_one_read_are_each_returned(self):
        both = line({"ok": True, "n": 1}) + line({"ok": True, "n": 2})
        # The first request is answered in two pieces holding both replies; the second gets nothing
        # new, so its reply must come from what the first read left over.
        fake = self.daemon([both[:5], both[5:]], b"")
        with bw.connect(fake.path) as wrist:
            self.assertEqual(wrist.request({"cmd": "status"})["n"], 1)
            self.assertEqual(wrist.request({"cmd": "status"})["n"], 2)

    def test_subscribe_yields_status_objects_on_a_connection_of_its_own(self):
        stream = line({"ok": True}) + line(dict(STATUS, seq=1)) + line(dict(STATUS, seq=2))
        fake = self.daemon(stream)
        wrist = bw.connect(fake.path)
        self.addCleanup(wrist.close)
        with wrist.subscribe(hz=20) as statuses:
            seqs = [next(statuses)["seq"], next(statuses)["seq"]]
        self.assertEqual(seqs, [1, 2])
        self.assertEqual(fake.requests, [{"cmd": "subscribe", "hz": 20}])
        self.assertEqual(fake.connections, 2)

    def test_a_refused_subscription_raises_request_refused(self):
        fake = self.daemon(line({"ok": False, "error": "hz out of range"}))
        with bw.connect(fake.path) as wrist:
            with wrist.subscribe(hz=5) as statuses:
                with self.assertRaises(bw.RequestRefused):
                    next(statuses)

    def test_subscribe_refuses_a_rate_that_is_not_positive(self):
        fake = self.daemon()
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(ValueError):
                wrist.subscribe(hz=0)

    def test_trajectory_sends_t0_and_the_points_as_one_compact_line(self):
        fake = self.daemon(line({"ok": True, "points": 2, "t0": 100.0, "t_end": 100.5,
                                 "clamped": False}))
        with bw.connect(fake.path) as wrist:
            reply = wrist.trajectory([(0.0, (0.1, -0.2, 0)), {"t": 0.5, "rpy": [0, 0.3, 0]}],
                                     t0=100)
        self.assertEqual(reply["t_end"], 100.5)
        self.assertEqual(fake.requests, [{"cmd": "trajectory", "t0": 100.0, "points": [
            {"t": 0.0, "rpy": [0.1, -0.2, 0.0]}, {"t": 0.5, "rpy": [0.0, 0.3, 0.0]}]}])
        self.assertNotIn(b" ", fake.lines[0])

    def test_trajectory_without_t0_leaves_it_to_the_daemon(self):
        fake = self.daemon(line({"ok": True}))
        with bw.connect(fake.path) as wrist:
            wrist.trajectory([(0.25, (0, 0, 0))])
        self.assertEqual(fake.requests, [{"cmd": "trajectory",
                                          "points": [{"t": 0.25, "rpy": [0.0, 0.0, 0.0]}]}])

    def test_a_trajectory_of_2000_points_goes_in_one_line(self):
        fake = self.daemon(line({"ok": True}))
        points = [(i / 3.0, (i / 7e3, -i / 9e3, 1 / (i + 1.0))) for i in range(2000)]
        with bw.connect(fake.path) as wrist:
            wrist.trajectory(points, t0=time.monotonic())
        self.assertEqual(len(fake.lines), 1)
        self.assertGreater(len(fake.lines[0]), 4096)
        self.assertEqual([(p["t"], tuple(p["rpy"])) for p in fake.requests[0]["points"]], points)

    def test_a_refused_trajectory_raises_request_refused(self):
        fake = self.daemon(line({"ok": False, "error": "not enabled", "code": "bad_field"}))
        with bw.connect(fake.path) as wrist:
            with self.assertRaises(bw.RequestRefused) as refused:
                wrist.trajectory([(0, (0, 0, 0))])
        self.assertEqual(refused.exception.error, "not enabled")

    def test_points_the_daemon_would_refuse_raise_value_error_before_anything_is_sent(self):
        fake = self.daemon(line(STATUS))
        bad = [
            [],
            [(0, (0, 0, 0))] * 2001,
            [(-0.1, (0, 0, 0))],
            [(0, (0, 0, 0)), (0, (0, 0, 0))],
            [(0, (0, 0, 0)), (0.2, (0, 0, 0)), (0.1, (0, 0, 0))],
            [(0, (0, float("nan"), 0))],
            [(0, (0, 0))],
            [{"t": 0}],
        ]
        with bw.connect(fake.path) as wrist:
            for points in bad:
                with self.assertRaises(ValueError, msg=repr(points)[:80]):
                    wrist.trajectory(points)
            with self.assertRaises(ValueError):
                wrist.trajectory([(0, (0, 0, 0))], t0=float("inf"))
            wrist.status()
        self.assertEqual(fake.requests, [{"cmd": "status"}])

    def test_send_chunks_calls_the_policy_on_its_schedule_and_sends_what_it_plans(self):
        fake = self.daemon(*[line({"ok": True, "n": i}) for i in range(3)])
        calls = []

        def policy(now):
            calls.append(now)
            return now + 0.1, [(0.0, (0, 0, 0)), (0.3, (0, 0.1 * len(calls), 0))]

        with bw.connect(fake.path) as wrist:
            sent = bw.send_chunks(wrist, policy, every=0.05, duration=0.12)
        self.assertEqual(len(sent), 3)  # at 0, 0.05 and 0.1 s
        self.assertEqual([c.reply["n"] for c in sent], [0, 1, 2])
        self.assertEqual([c.at for c in sent], calls)
        self.assertEqual([r["t0"] for r in fake.requests], [now + 0.1 for now in calls])
        self.assertEqual(fake.requests[2]["points"][1]["rpy"], [0.0, 0.1 * 3, 0.0])
        # Absolute schedule: each call at or after its slot.
        for k in range(3):
            self.assertGreaterEqual(calls[k] - calls[0], k * 0.05 - 1e-3)

    def test_send_chunks_stops_when_the_policy_returns_none(self):
        fake = self.daemon(line({"ok": True}))
        plans = [(None, [(0, (0, 0, 0))]), None]
        with bw.connect(fake.path) as wrist:
            sent = bw.send_chunks(wrist, lambda now: plans.pop(0), every=0.01)
        self.assertEqual(len(sent), 1)
        self.assertEqual(fake.requests, [{"cmd": "trajectory",
                                          "points": [{"t": 0.0, "rpy": [0.0, 0.0, 0.0]}]}])


class ClientOverTcp(unittest.TestCase):
    def test_a_host_and_port_address_reaches_a_tcp_forward_of_the_socket(self):
        fake = FakeDaemon([line(STATUS), [line({"ok": True}), line(dict(STATUS, state="enabled"))]],
                          tcp=True)
        self.addCleanup(fake.close)
        with bw.connect(fake.path) as wrist:
            self.assertEqual(wrist.status()["state"], "ready")
            with wrist.subscribe(hz=10) as statuses:
                self.assertEqual(next(statuses)["state"], "enabled")
        self.assertEqual([r["cmd"] for r in fake.requests], ["status", "subscribe"])
        self.assertEqual(fake.connections, 2)

    def test_a_tcp_address_that_is_not_host_and_port_raises_value_error(self):
        with self.assertRaises(ValueError):
            bw.connect(("127.0.0.1", "7000"))


class AsyncClientAgainstFakeDaemon(unittest.TestCase):
    def run_async(self, fake, body):
        import bytewrist.aio

        async def main():
            async with await bytewrist.aio.connect(fake.path, timeout=2) as wrist:
                return await body(wrist)
        return asyncio.run(main())

    def daemon(self, *replies, tcp=False):
        fake = FakeDaemon(replies, tcp=tcp)
        self.addCleanup(fake.close)
        return fake

    def test_requests_are_sent_and_answered_in_order(self):
        fake = self.daemon(line({"ok": True}), line({"ok": True, "clamped": False}), line(STATUS))

        async def body(wrist):
            await wrist.enable()
            reply = await wrist.set(0.1, 0.2, 0.3)
            return reply, (await wrist.status())["state"]
        reply, state = self.run_async(fake, body)
        self.assertEqual((reply["clamped"], state), (False, "ready"))
        self.assertEqual(fake.requests[:2], [{"cmd": "enable"},
                                             {"cmd": "set", "rpy": [0.1, 0.2, 0.3]}])

    def test_set_sends_a_ttl_only_when_given(self):
        fake = self.daemon(line({"ok": True}), line({"ok": True}))

        async def body(wrist):
            await wrist.set(0.0, 0.1, 0.0, ttl=0.05)
            await wrist.set(0.0, 0.2, 0.0)
        self.run_async(fake, body)
        self.assertEqual(fake.requests, [{"cmd": "set", "rpy": [0.0, 0.1, 0.0], "ttl": 0.05},
                                         {"cmd": "set", "rpy": [0.0, 0.2, 0.0]}])

    def test_a_refusal_and_a_hang_up_raise_the_same_errors_as_the_blocking_client(self):
        fake = self.daemon(line({"ok": False, "error": "not enabled"}), None)

        async def body(wrist):
            with self.assertRaises(bw.RequestRefused) as refused:
                await wrist.trajectory([(0.0, (0, 0, 0))])
            with self.assertRaises(bw.DaemonUnreachable):
                await wrist.status()
            return refused.exception.error
        self.assertEqual(self.run_async(fake, body), "not enabled")

    def test_a_subscription_streams_statuses_on_its_own_connection_over_tcp(self):
        fake = self.daemon(line({"ok": True}), [line(STATUS), line(dict(STATUS, state="enabled"))],
                           tcp=True)

        async def body(wrist):
            await wrist.enable()
            async with await wrist.subscribe(hz=50) as statuses:
                return [(await statuses.__anext__())["state"] for _ in range(2)]
        self.assertEqual(self.run_async(fake, body), ["ready", "enabled"])
        self.assertEqual(fake.connections, 2)

    def test_send_chunks_awaits_a_coroutine_policy_and_sends_each_chunk(self):
        fake = self.daemon(*[line({"ok": True, "points": 1})] * 2)

        async def body(wrist):
            import bytewrist.aio

            async def policy(now):
                return now, [(0.0, (0.0, 0.1, 0.0))]
            return await bytewrist.aio.send_chunks(wrist, policy, every=0.05, duration=0.08)
        sent = self.run_async(fake, body)
        self.assertEqual(len(sent), 2)
        self.assertEqual([r["cmd"] for r in fake.requests], ["trajectory"] * 2)


class WhichDaemon(unittest.TestCase):
    """A wrist's socket, and the default's fallback to the one wrist served (the run directory
    is a temp directory here)."""

    def setUp(self):
        self.saved = os.environ.pop("BYTEWRIST_SOCKET", None)
        self.addCleanup(self.restore)

    def restore(self):
        if self.saved is not None:
            os.environ["BYTEWRIST_SOCKET"] = self.saved

    def test_a_wrist_is_the_service_instances_socket(self):
        self.assertEqual(protocol.wrist_socket("left"), "/run/bytewrist/left.sock")
        self.assertEqual(protocol.candidates(None, "left"), ["/run/bytewrist/left.sock"])
        with self.assertRaises(ValueError):
            protocol.wrist_socket("../left")

    def test_the_default_falls_back_to_the_one_wrist_served(self):
        fake = FakeDaemon([line(STATUS)])
        self.addCleanup(fake.close)
        directory = os.path.dirname(fake.path)
        self.assertEqual(protocol.candidates(None, None, directory),
                         [os.path.join(directory, "bytewrist.sock"), fake.path])
        os.environ["BYTEWRIST_SOCKET"] = "/nowhere.sock"
        self.assertEqual(protocol.candidates(None, None, directory), ["/nowhere.sock"])

    def test_a_client_that_finds_no_daemon_names_every_path_it_tried(self):
        folder = tempfile.TemporaryDirectory()
        self.addCleanup(folder.cleanup)
        directory = folder.name
        stale = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)  # bound, never listening
        self.addCleanup(stale.close)
        stale.bind(os.path.join(directory, "left.sock"))
        tried = protocol.candidates(None, None, directory)
        self.assertEqual(len(tried), 2)
        original = protocol.candidates
        protocol.candidates = lambda path, wrist: original(path, wrist, directory)
        self.addCleanup(setattr, protocol, "candidates", original)
        with self.assertRaises(bw.DaemonUnreachable) as caught:
            bw.connect()
        self.assertIn("no daemon at %s or %s" % tuple(tried), str(caught.exception))


if __name__ == "__main__":
    unittest.main(verbosity=2)
