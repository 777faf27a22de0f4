"""Bad requests and misbehaving clients through the real, enabled daemon: each gets its specific
answer, other clients keep being served, the loop keeps cycling, the daemon stays enabled, and no
frame on the bus commands a pose outside the workspace limit. Bytes no well-behaved client sends
go through RawConnection; everything else through the shipped client."""

import json
import math
import socket
import threading
import time

import pytest

import bytewrist_kit as kit

LIMIT = 0.68  # workspace radius - margin of the test config: where setpoints are clamped to
REPLY_TIMEOUT = 20.0


class RawConnection:
    """Bytes in, reply objects out (None once the daemon closed the connection)."""

    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(REPLY_TIMEOUT)
        self.sock.connect(path)
        self.buffer = b""

    def send(self, data):
        self.sock.sendall(data)

    def read(self):
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                return None
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return json.loads(line)

    def ask(self, data):
        self.send(data)
        return self.read()

    def close(self):
        self.sock.close()


def is_status(reply):
    return reply is not None and reply.get("ok") is True and "state" in reply and "loop" in reply


# (request bytes, the answer): "clamped"/"accepted" = ok and clamped or not, inside the limit;
# "status" = a status object; otherwise the error code the reply must carry.
CASES = {
    "inside setpoint": (b'{"cmd":"set","rpy":[0.1,0.1,0.0]}', "accepted"),
    "beyond the limit": (b'{"cmd":"set","rpy":[2.0,2.0,0.0]}', "clamped"),
    "just beyond the limit": (b'{"cmd":"set","rpy":[0.69,0.0,0.0]}', "clamped"),
    "pitch far beyond": (b'{"cmd":"set","rpy":[0.0,-5.0,1.0]}', "clamped"),
    "huge but finite": (b'{"cmd":"set","rpy":[999.0,-999.0,999.0]}', "clamped"),
    "beyond the magnitude bound": (b'{"cmd":"set","rpy":[1001,0,0]}', "bad_field"),
    "1e300": (b'{"cmd":"set","rpy":[1e300,-1e300,0]}', "bad_field"),
    "1e400 overflows a double": (b'{"cmd":"set","rpy":[1e400,0,0]}', "number_overflow"),
    "NaN literal": (b'{"cmd":"set","rpy":[NaN,0,0]}', "malformed_json"),
    "Infinity literal": (b'{"cmd":"set","rpy":[Infinity,0,0]}', "malformed_json"),
    "-Infinity literal": (b'{"cmd":"set","rpy":[0,-Infinity,0]}', "malformed_json"),
    "NaN as a string": (b'{"cmd":"set","rpy":["NaN",0,0]}', "bad_field"),
    "null component": (b'{"cmd":"set","rpy":[null,0,0]}', "bad_field"),
    "boolean component": (b'{"cmd":"set","rpy":[true,0,0]}', "bad_field"),
    "nested array": (b'{"cmd":"set","rpy":[[0.1],0,0]}', "bad_field"),
    "one component": (b'{"cmd":"set","rpy":[0.1]}', "bad_field"),
    "two components": (b'{"cmd":"set","rpy":[0.1,0.2]}', "bad_field"),
    "four components": (b'{"cmd":"set","rpy":[0.1,0.2,0.3,0.4]}', "bad_field"),
    "rpy a string": (b'{"cmd":"set","rpy":"up"}', "bad_field"),
    "rpy an object": (b'{"cmd":"set","rpy":{"r":0}}', "bad_field"),
    "rpy missing": (b'{"cmd":"set"}', "bad_field"),
    "cmd a number": (b'{"cmd":5}', "bad_command"),
    "cmd missing": (b'{"rpy":[0,0,0]}', "bad_command"),
    "unknown command": (b'{"cmd":"fly"}', "unknown_command"),
    "command in capitals": (b'{"cmd":"STATUS"}', "unknown_command"),
    "unknown field": (b'{"cmd":"status","verbose":true}', "unknown_field"),
    "set with a stray field": (b'{"cmd":"set","rpy":[0,0,0],"force":1}', "unknown_field"),
    "id of the wrong type": (b'{"cmd":"status","id":[1]}', "bad_field"),
    "subscribe at 0 Hz": (b'{"cmd":"subscribe","hz":0}', "bad_field"),
    "subscribe at 1 MHz": (b'{"cmd":"subscribe","hz":1e6}', "bad_field"),
    "subscribe hz a string": (b'{"cmd":"subscribe","hz":"fast"}', "bad_field"),
    "not JSON": (b"this is not json", "malformed_json"),
    "truncated object": (b'{"cmd":"set","rpy":[0.1,', "malformed_json"),
    "a JSON array": (b'["status"]', "not_an_object"),
    "a JSON number": (b"42", "not_an_object"),
    "a JSON string": (b'"status"', "not_an_object"),
    "an empty object": (b"{}", "bad_command"),
    "invalid UTF-8": (b'{"cmd":"\xff\xfe"}', "malformed_json"),
    "a NUL byte": (b'{"cmd":"sta\x00tus"}', "malformed_json"),
    "deeply nested": (b"[" * 1500 + b"]" * 1500, "not_an_object"),
    "CRLF line end": (b'{"cmd":"status"}\r', "status"),
    "status with an id": (b'{"cmd":"status","id":"probe-1"}', "status"),
    "last: inside again": (b'{"cmd":"set","rpy":[0.0,0.3,0.2]}', "accepted"),
}


def answered_as(reply, expected):
    if expected == "status":
        return is_status(reply)
    if reply is None:
        return False
    if expected in ("accepted", "clamped"):
        if reply.get("ok") is not True or reply.get("clamped") is not (expected == "clamped"):
            return False
        r = reply["rpy"]
        return all(isinstance(v, float) for v in r) and r[0] ** 2 + r[1] ** 2 <= LIMIT**2 + 1e-9
    return reply.get("ok") is False and reply.get("code") == expected and bool(reply.get("error"))


def loop_counts(s):
    return s["loop"]["cycles"], s["loop"]["overruns"]


@pytest.fixture
def moving_wrist(config, bus, wrist):
    """An enabled wrist at rest; when the test is done: still enabled, the loop went on cycling,
    and every commanded pose on the bus inside the limit and within the rate limit."""
    c = config()
    w = wrist(c)
    w.move_to(0.0, 0.0, 0.0)
    before = loop_counts(w.status())
    yield w
    s = w.assert_enabled()
    ran, late = [a - b for a, b in zip(loop_counts(s), before)]
    assert ran > 0, "the loop did not cycle"
    # Overruns printed, not bounded: on the shared host one is as often the host's stall.
    print("the loop ran %d cycles, %d overruns" % (ran, late))
    kit.limit_check(c, bus, pose_rate=True)
    w.close()
    assert w.daemon.stop() == 0


def test_each_bad_request_gets_its_specific_answer_on_a_connection_that_stays_served(
        moving_wrist):
    path = moving_wrist.config.socket
    client = RawConnection(path)
    wrong = []
    for name, (request, expected) in CASES.items():
        reply = client.ask(request + b"\n")
        if not answered_as(reply, expected):
            wrong.append((name, expected, reply))
    assert not wrong, wrong
    # Oversized lines: answered too_long and closed, without waiting for the newline.
    for request in (b'{"cmd":"set","rpy":[' + b"0," * 32768,
                    b'{"cmd":"status","id":"' + b"x" * 5000 + b'"}\n'):
        c = RawConnection(path)
        c.send(request)
        reply = c.read()
        try:
            closed = c.read() is None
        except ConnectionResetError:  # closed with our unread bytes still in its buffer
            closed = True
        c.close()
        assert reply is not None and reply.get("code") == "too_long" and closed, reply
    assert is_status(client.ask(b'{"cmd":"status"}\n'))
    client.close()
    moving_wrist.setpoint = (0.0, 0.3, 0.2)  # the last set above, for a recovery after a stall
    moving_wrist.wait_status(lambda s: kit.pose_error(s["rpy_meas"], [0.0, 0.3, 0.2]) < 0.03,
                             "the last (inside) setpoint to be reached", 60)


def test_a_setpoint_beyond_the_limit_is_clamped_onto_it_and_held(moving_wrist):
    reply = moving_wrist.set(2.0, 2.0, 0.0)
    assert reply["clamped"] is True and math.hypot(*reply["rpy"][:2]) <= LIMIT + 1e-9
    moving_wrist.wait_status(lambda s: abs(math.hypot(*s["rpy_meas"][:2]) - LIMIT) < 0.02,
                             "the wrist to reach the clamped setpoint", 60)
    time.sleep(1)
    assert abs(math.hypot(*moving_wrist.status()["rpy_meas"][:2]) - LIMIT) < 0.02


def test_a_client_that_never_reads_is_dropped_while_others_are_served(moving_wrist):
    path = moving_wrist.config.socket
    lazy = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    lazy.settimeout(REPLY_TIMEOUT)
    lazy.connect(path)
    lazy.sendall(b'{"cmd":"subscribe","hz":1000}\n')
    try:  # replies it never reads pile up beyond the daemon's per-client output bound
        for _ in range(4000):
            lazy.sendall(b'{"cmd":"status"}\n')
    except (BrokenPipeError, ConnectionResetError, socket.timeout):
        pass  # already dropped, or no longer read by the daemon: both fine
    for _ in range(20):
        assert is_status(moving_wrist.client.status())
        time.sleep(0.05)
    # A dropped connection ends (end-of-file) after the bytes in flight; a live one would go on
    # streaming its 1 kHz subscription.
    dropped = False
    lazy.settimeout(5)
    end = time.monotonic() + 20
    try:
        while time.monotonic() < end:
            if not lazy.recv(1 << 20):
                dropped = True
                break
    except ConnectionResetError:
        dropped = True
    except socket.timeout:
        pass
    lazy.close()
    assert dropped, "the never-reading client was not dropped"
    assert is_status(moving_wrist.client.status())


def test_300_connections_are_each_served_or_told_too_many_clients(moving_wrist):
    path = moving_wrist.config.socket
    clients = [RawConnection(path) for _ in range(300)]
    for c in clients:
        try:
            c.send(b'{"cmd":"status"}\n')
        except (BrokenPipeError, ConnectionResetError):
            pass  # a refused connection may already be closed
    served = refused = unanswered = 0
    for c in clients:
        try:
            reply = c.read()
        except (socket.timeout, ConnectionResetError):
            reply = None
        if reply and reply.get("code") == "too_many_clients":
            refused += 1
        elif is_status(reply):
            served += 1
        else:
            unanswered += 1
        c.close()
    assert unanswered == 0 and served > 0, (served, refused, unanswered)
    assert served <= moving_wrist.config.data["ipc"]["max_clients"], served
    time.sleep(0.5)
    assert is_status(RawConnection(path).ask(b'{"cmd":"status"}\n')), "a new client not served"


def test_a_setpoint_flood_is_answered_in_full_while_another_client_is_served(moving_wrist):
    path = moving_wrist.config.socket
    flooder = RawConnection(path)
    stop = threading.Event()
    answers = []

    def ask_status():
        asker = kit.bytewrist_client.connect(path, REPLY_TIMEOUT)
        while not stop.is_set():
            answers.append(is_status(asker.status()))
            time.sleep(0.02)
        asker.close()
    thread = threading.Thread(target=ask_status)
    thread.start()
    setpoints = [b'{"cmd":"set","rpy":[%.3f,%.3f,%.3f]}\n' % (
        0.5 * ((i * 7) % 5 - 2) / 2, 0.9 * ((i * 3) % 7 - 3) / 3, 0.1 * i) for i in range(50)]
    setpoints += [b'{"cmd":"set","rpy":[5,5,0]}\n', b'{"cmd":"set","rpy":[NaN,0,0]}\n']
    sent = replies = wrong = 0
    end = time.monotonic() + 10
    try:
        while time.monotonic() < end:
            batch = [setpoints[(sent + k) % len(setpoints)] for k in range(32)]
            flooder.send(b"".join(batch))
            for request in batch:
                reply = flooder.read()
                replies += reply is not None
                if b"NaN" in request:
                    wrong += not (reply and reply.get("ok") is False)
                else:
                    r = reply["rpy"] if reply and reply.get("ok") else [9, 9, 9]
                    wrong += r[0] ** 2 + r[1] ** 2 > LIMIT**2 + 1e-9
            sent += len(batch)
    finally:
        stop.set()
        thread.join()
    assert replies == sent and wrong == 0, (sent, replies, wrong)
    assert len(answers) >= 5 and all(answers), "the other client was not served meanwhile"
    flooder.ask(b'{"cmd":"set","rpy":[0.1,0.2,0.0]}\n')
    moving_wrist.setpoint = (0.1, 0.2, 0.0)  # for a recovery after a stall
    flooder.close()
    moving_wrist.wait_status(lambda s: kit.pose_error(s["rpy_meas"], [0.1, 0.2, 0.0]) < 0.03,
                             "the flood's last setpoint to be reached", 60)
