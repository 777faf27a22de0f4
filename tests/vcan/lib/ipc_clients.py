#!/usr/bin/env python3
"""Misbehaving and demanding clients of the daemon's socket, for tests/vcan/badinput_*.sh
(python3 standard library only; Unix socket on the loopback file system, nothing else).

  ipc_clients.py table SOCK          the bad-input table: each request, the reply it must get
  ipc_clients.py never-read SOCK     a client that subscribes at 1 kHz and never reads, while a
                                     second connection keeps asking for status
  ipc_clients.py many SOCK N         N simultaneous connections, then one more after they close
  ipc_clients.py flood SOCK SECONDS  one client sends setpoints as fast as it can (reading its
                                     replies), a second asks for status every 20 ms
  ipc_clients.py until SOCK EXPR SECONDS   polls status (object `s`) on one connection until the
                                     Python expression EXPR is true (exit 0) or SECONDS pass (1)
  ipc_clients.py during SOCK EXPR SECONDS  polls status for SECONDS; exit 1 (printing the status)
                                     as soon as EXPR is false
(until/during replace a bytewristctl + python3 start per poll: process start-up is slow in UML.)

Each prints what happened (one line per finding, "name: detail") and exits 1 on a wrong reply.
"""
import json
import socket
import sys
import threading
import time

TIMEOUT = 20.0  # seconds for any one reply: generous, user-mode Linux is slow


def connect(path):
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.settimeout(TIMEOUT)
    sock.connect(path)
    return sock


class Line:
    """Newline-delimited JSON over one connection."""

    def __init__(self, path):
        self.sock = connect(path)
        self.buffer = b""

    def send(self, data):
        self.sock.sendall(data)

    def read(self):
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                return None  # closed by the daemon
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return json.loads(line)

    def ask(self, data):
        self.send(data)
        return self.read()

    def close(self):
        self.sock.close()


def status_ok(reply):
    return reply is not None and reply.get("ok") is True and "state" in reply and "loop" in reply


# (name, request bytes, expectation): "clamped" = ok and clamped onto the limit; "accepted" = ok,
# not clamped; "status" = a status object; otherwise the error code the reply must carry.
# "close" after a code: the daemon must then close the connection.
LIMIT = 0.68  # workspace radius - margin of the test config
CASES = [
    ("inside setpoint", b'{"cmd":"set","rpy":[0.1,0.1,0.0]}', "accepted"),
    ("beyond the limit", b'{"cmd":"set","rpy":[2.0,2.0,0.0]}', "clamped"),
    ("pitch far beyond", b'{"cmd":"set","rpy":[0.0,-5.0,1.0]}', "clamped"),
    ("huge but finite", b'{"cmd":"set","rpy":[999.0,-999.0,999.0]}', "clamped"),
    ("beyond the magnitude bound", b'{"cmd":"set","rpy":[1001,0,0]}', "bad_field"),
    ("1e300", b'{"cmd":"set","rpy":[1e300,-1e300,0]}', "bad_field"),
    ("1e400 overflows a double", b'{"cmd":"set","rpy":[1e400,0,0]}', "number_overflow"),
    ("NaN literal", b'{"cmd":"set","rpy":[NaN,0,0]}', "malformed_json"),
    ("Infinity literal", b'{"cmd":"set","rpy":[Infinity,0,0]}', "malformed_json"),
    ("-Infinity literal", b'{"cmd":"set","rpy":[0,-Infinity,0]}', "malformed_json"),
    ("NaN as a string", b'{"cmd":"set","rpy":["NaN",0,0]}', "bad_field"),
    ("null component", b'{"cmd":"set","rpy":[null,0,0]}', "bad_field"),
    ("boolean component", b'{"cmd":"set","rpy":[true,0,0]}', "bad_field"),
    ("nested array", b'{"cmd":"set","rpy":[[0.1],0,0]}', "bad_field"),
    ("two components", b'{"cmd":"set","rpy":[0.1,0.2]}', "bad_field"),
    ("four components", b'{"cmd":"set","rpy":[0.1,0.2,0.3,0.4]}', "bad_field"),
    ("rpy a string", b'{"cmd":"set","rpy":"up"}', "bad_field"),
    ("rpy an object", b'{"cmd":"set","rpy":{"r":0}}', "bad_field"),
    ("rpy missing", b'{"cmd":"set"}', "bad_field"),
    ("cmd a number", b'{"cmd":5}', "bad_command"),
    ("cmd missing", b'{"rpy":[0,0,0]}', "bad_command"),
    ("unknown command", b'{"cmd":"fly"}', "unknown_command"),
    ("command in capitals", b'{"cmd":"STATUS"}', "unknown_command"),
    ("unknown field", b'{"cmd":"status","verbose":true}', "unknown_field"),
    ("set with a stray field", b'{"cmd":"set","rpy":[0,0,0],"force":1}', "unknown_field"),
    ("id of the wrong type", b'{"cmd":"status","id":[1]}', "bad_field"),
    ("subscribe at 0 Hz", b'{"cmd":"subscribe","hz":0}', "bad_field"),
    ("subscribe at 1 MHz", b'{"cmd":"subscribe","hz":1e6}', "bad_field"),
    ("subscribe hz a string", b'{"cmd":"subscribe","hz":"fast"}', "bad_field"),
    ("not JSON", b"this is not json", "malformed_json"),
    ("truncated object", b'{"cmd":"set","rpy":[0.1,', "malformed_json"),
    ("a JSON array", b'["status"]', "not_an_object"),
    ("a JSON number", b"42", "not_an_object"),
    ("a JSON string", b'"status"', "not_an_object"),
    ("an empty object", b"{}", "bad_command"),
    ("invalid UTF-8", b'{"cmd":"\xff\xfe"}', "malformed_json"),
    ("a NUL byte", b'{"cmd":"sta\x00tus"}', "malformed_json"),
    ("deeply nested", b"[" * 1500 + b"]" * 1500, "not_an_object"),
    ("CRLF line end", b'{"cmd":"status"}\r', "status"),
    ("status with an id", b'{"cmd":"status","id":"probe-1"}', "status"),
    ("last: inside again", b'{"cmd":"set","rpy":[0.0,0.3,0.2]}', "accepted"),
]


def check(name, reply, expected):
    if expected == "status":
        return status_ok(reply)
    if reply is None:
        return False
    if expected in ("accepted", "clamped"):
        if reply.get("ok") is not True or reply.get("clamped") is not (expected == "clamped"):
            return False
        r = reply["rpy"]
        return all(isinstance(v, float) for v in r) and r[0] ** 2 + r[1] ** 2 <= LIMIT**2 + 1e-9
    return reply.get("ok") is False and reply.get("code") == expected and bool(reply.get("error"))


def table(path):
    bad = 0
    client = Line(path)
    for name, request, expected in CASES:
        reply = client.ask(request + b"\n")
        good = check(name, reply, expected)
        bad += not good
        shown = json.dumps(reply)[:110] if reply is not None else "connection closed"
        print(f"{'ok ' if good else 'BAD'} {name:28} -> {expected:16} {shown}")
    # Oversized: a line beyond the limit is answered with too_long and the connection is closed;
    # the daemon does not wait for the newline (nor buffer megabytes of it).
    for name, request in (("oversized line (64 KiB)", b'{"cmd":"set","rpy":[' + b"0," * 32768),
                          ("oversized but valid JSON", b'{"cmd":"status","id":"' + b"x" * 5000 +
                           b'"}\n')):
        c = Line(path)
        c.send(request)
        reply = c.read()
        try:
            closed = c.read() is None
        except ConnectionResetError:  # closed with our unread bytes still in its buffer
            closed = True
        good = reply is not None and reply.get("code") == "too_long" and closed
        bad += not good
        print(f"{'ok ' if good else 'BAD'} {name:28} -> too_long, closed  "
              f"{json.dumps(reply)[:80]} closed={closed}")
        c.close()
    # The first connection is still served after all that.
    good = status_ok(client.ask(b'{"cmd":"status"}\n'))
    bad += not good
    print(f"{'ok ' if good else 'BAD'} {'same connection afterwards':28} -> status")
    client.close()
    return 1 if bad else 0


def never_read(path):
    lazy = connect(path)
    lazy.sendall(b'{"cmd":"subscribe","hz":1000}\n')
    # Replies it will never read pile up too: more than the daemon's per-client output bound.
    try:
        for _ in range(4000):
            lazy.sendall(b'{"cmd":"status"}\n')
    except (BrokenPipeError, ConnectionResetError, socket.timeout):
        pass  # already dropped, or the daemon stopped reading us: both fine
    other = Line(path)
    answered = 0
    for _ in range(20):
        answered += status_ok(other.ask(b'{"cmd":"status"}\n'))
        time.sleep(0.05)
    # Now read what the lazy client was sent: a dropped connection ends (end-of-file) after the
    # bytes that were in flight; a live one would go on streaming its 1 kHz subscription.
    dropped, got = False, 0
    lazy.settimeout(5)
    deadline = time.monotonic() + 20
    try:
        while time.monotonic() < deadline:
            chunk = lazy.recv(1 << 20)
            if not chunk:
                dropped = True
                break
            got += len(chunk)
    except ConnectionResetError:
        dropped = True
    except socket.timeout:
        pass
    lazy.close()
    print(f"never-read: other connection answered {answered} status requests meanwhile")
    print(f"never-read: dropped by the daemon: {dropped} (after {got} bytes had reached it)")
    good = answered == 20 and status_ok(other.ask(b'{"cmd":"status"}\n'))
    other.close()
    return 0 if good and dropped else 1


def many(path, n):
    clients, refused, served, failed = [], 0, 0, 0
    for _ in range(n):
        clients.append(connect(path))
    for sock in clients:
        try:
            sock.sendall(b'{"cmd":"status"}\n')
        except (BrokenPipeError, ConnectionResetError):
            pass  # a refused connection may already be closed
    for sock in clients:
        data = b""
        try:
            while b"\n" not in data:
                chunk = sock.recv(65536)
                if not chunk:
                    break
                data += chunk
        except (socket.timeout, ConnectionResetError):
            pass
        reply = json.loads(data.split(b"\n", 1)[0]) if b"\n" in data else None
        if reply and reply.get("code") == "too_many_clients":
            refused += 1
        elif status_ok(reply):
            served += 1
        else:
            failed += 1
    for sock in clients:
        sock.close()
    time.sleep(0.5)
    after = Line(path)
    later = status_ok(after.ask(b'{"cmd":"status"}\n'))
    after.close()
    print(f"many: {n} connections: {served} served, {refused} told too_many_clients, "
          f"{failed} without an answer; a new connection afterwards served: {later}")
    return 0 if failed == 0 and served > 0 and later else 1


def flood(path, seconds):
    flooder = Line(path)
    sent = replies = wrong = 0
    stop = threading.Event()
    latencies = []

    def status_asker():
        asker = Line(path)
        while not stop.is_set():
            begin = time.monotonic()
            if status_ok(asker.ask(b'{"cmd":"status"}\n')):
                latencies.append(time.monotonic() - begin)
            time.sleep(0.02)
        asker.close()

    thread = threading.Thread(target=status_asker)
    thread.start()
    setpoints = [b'{"cmd":"set","rpy":[%.3f,%.3f,%.3f]}\n' % (0.5 * ((i * 7) % 5 - 2) / 2,
                                                           0.9 * ((i * 3) % 7 - 3) / 3, 0.1 * i)
                 for i in range(50)]
    setpoints += [b'{"cmd":"set","rpy":[5,5,0]}\n', b'{"cmd":"set","rpy":[NaN,0,0]}\n']
    end = time.monotonic() + seconds
    i = 0
    while time.monotonic() < end:
        batch = b"".join(setpoints[(i + k) % len(setpoints)] for k in range(32))
        flooder.send(batch)
        sent += 32
        for k in range(32):
            reply = flooder.read()
            replies += reply is not None
            request = setpoints[(i + k) % len(setpoints)]
            if b"NaN" in request:
                wrong += not (reply and reply.get("ok") is False)
            else:
                r = reply["rpy"] if reply and reply.get("ok") else [9, 9, 9]
                wrong += r[0] ** 2 + r[1] ** 2 > LIMIT**2 + 1e-9
        i += 32
    stop.set()
    thread.join()
    flooder.send(b'{"cmd":"set","rpy":[0.1,0.2,0.0]}\n')
    flooder.read()
    flooder.close()
    rate = sent / seconds
    worst = max(latencies) if latencies else None
    print(f"flood: {sent} setpoints in {seconds:.0f} s ({rate:.0f}/s), {replies} replies, "
          f"{wrong} wrong; second connection: {len(latencies)} status answers, slowest "
          f"{worst * 1000 if worst is not None else float('nan'):.0f} ms")
    return 0 if wrong == 0 and replies == sent and len(latencies) >= 5 else 1


def poll(path, expression, seconds, want):
    client = Line(path)
    end = time.monotonic() + seconds
    while True:
        s = client.ask(b'{"cmd":"status"}\n')
        if not status_ok(s):
            print(f"no status: {s}")
            return 1
        if bool(eval(expression, {}, {"s": s})) is want:
            if want:
                return 0
            print(json.dumps(s))
            return 1
        if time.monotonic() > end:
            if want:
                print(json.dumps(s))
            return 1 if want else 0
        time.sleep(0.05)


def main(argv):
    if len(argv) == 3 and argv[1] == "table":
        return table(argv[2])
    if len(argv) == 3 and argv[1] == "never-read":
        return never_read(argv[2])
    if len(argv) == 4 and argv[1] == "many":
        return many(argv[2], int(argv[3]))
    if len(argv) == 4 and argv[1] == "flood":
        return flood(argv[2], float(argv[3]))
    if len(argv) == 5 and argv[1] in ("until", "during"):
        return poll(argv[2], argv[3], float(argv[4]), argv[1] == "until")
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
