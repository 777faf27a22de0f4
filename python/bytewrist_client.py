"""Client for bytewristd, the ByteWrist controller daemon (Python standard library only).

The daemon serves newline-delimited JSON on a Unix stream socket: one request object per line, one
reply object per request, each with "ok" (and "error" when false). Angles are radians, rpy is
[roll, pitch, yaw]. Example::

    import bytewrist_client as bw
    with bw.connect("/run/bytewrist/left.sock") as wrist:
        wrist.enable()
        wrist.set(0.0, 0.3, 0.0)
        for status in wrist.subscribe(hz=50):
            print(status["rpy_meas"])

Time-stamped motion: ``wrist.trajectory([(0.0, (0, 0, 0)), (0.5, (0, 0.3, 0))], t0=time.monotonic()
+ 0.2)`` (times relative to t0 on CLOCK_MONOTONIC, the clock of status "t"); a policy that plans a
chunk every half second runs with ``send_chunks(wrist, policy, every=0.5, duration=10)``.

Errors are typed: DaemonUnreachable (no daemon, connection lost, no reply in time), RequestRefused
(the daemon answered "ok": false; .error says why, .reply holds the whole reply), ProtocolError (the
daemon's reply is not a JSON object). All derive from BytewristError.
"""

import collections
import itertools
import json
import math
import os
import socket
import time

__all__ = [
    "BytewristError",
    "DaemonUnreachable",
    "RequestRefused",
    "ProtocolError",
    "Client",
    "Subscription",
    "connect",
    "send_chunks",
    "SentChunk",
    "DEFAULT_SOCKET",
    "MAX_TRAJECTORY_POINTS",
]

DEFAULT_SOCKET = os.environ.get("BYTEWRIST_SOCKET", "/run/bytewrist/bytewrist.sock")

# The most points a client puts in one trajectory request (the daemon takes at least this many).
MAX_TRAJECTORY_POINTS = 2000

# A reply longer than this is not something the daemon sends: treat it as a protocol error rather
# than buffering without bound.
_MAX_LINE = 1 << 20


class BytewristError(Exception):
    """Base of every error this module raises about the daemon."""


class DaemonUnreachable(BytewristError):
    """The daemon's socket cannot be reached, the connection broke, or no reply came in time."""


class RequestRefused(BytewristError):
    """The daemon answered the request with "ok": false."""

    def __init__(self, request, reply):
        self.request = request
        self.reply = reply
        self.error = reply.get("error", "refused without a reason")
        super().__init__("%s: %s" % (request.get("cmd", "request"), self.error))


class ProtocolError(BytewristError):
    """The daemon sent something that is not a newline-terminated JSON object."""


class _LineChannel:
    """One connection: sends request lines, reads reply lines."""

    def __init__(self, path, timeout):
        self.path = path
        self._buffer = b""
        try:
            self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        except OSError as e:
            raise DaemonUnreachable("cannot create a Unix socket: %s" % e) from e
        self._sock.settimeout(timeout)
        try:
            self._sock.connect(path)
        except (OSError, socket.timeout) as e:
            self._sock.close()
            raise DaemonUnreachable("cannot connect to %s: %s" % (path, e)) from e

    def send(self, obj):
        try:
            line = json.dumps(obj, allow_nan=False, separators=(",", ":")) + "\n"
        except (TypeError, ValueError) as e:
            raise ValueError("request cannot be sent as JSON: %s" % e) from e
        try:
            self._sock.sendall(line.encode())
        except (OSError, socket.timeout) as e:
            raise DaemonUnreachable("lost the connection to %s: %s" % (self.path, e)) from e

    def receive(self):
        while b"\n" not in self._buffer:
            if len(self._buffer) > _MAX_LINE:
                raise ProtocolError("reply longer than %d bytes without a newline" % _MAX_LINE)
            try:
                chunk = self._sock.recv(65536)
            except socket.timeout as e:
                raise DaemonUnreachable("no reply from %s in time" % self.path) from e
            except OSError as e:
                raise DaemonUnreachable("lost the connection to %s: %s" % (self.path, e)) from e
            if not chunk:
                raise DaemonUnreachable("%s closed the connection" % self.path)
            self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        try:
            reply = json.loads(line)
        except (UnicodeDecodeError, ValueError) as e:
            raise ProtocolError("reply is not JSON: %r" % line[:200]) from e
        if not isinstance(reply, dict):
            raise ProtocolError("reply is not a JSON object: %r" % line[:200])
        return reply

    def close(self):
        self._sock.close()


def _checked(request, reply):
    ok = reply.get("ok")
    if ok is False:
        raise RequestRefused(request, reply)
    if ok is not True:
        raise ProtocolError('reply has no boolean "ok": %r' % (reply,))
    return reply


class Subscription:
    """Status objects streamed at a fixed rate on a connection of their own; iterate, then close()."""

    def __init__(self, path, hz, timeout):
        self._request = {"cmd": "subscribe", "hz": int(hz) if hz == int(hz) else hz}
        self._channel = _LineChannel(path, timeout)
        self._channel.send(self._request)

    def __iter__(self):
        return self

    def __next__(self):
        while True:
            reply = self._channel.receive()
            # A refusal ends the stream; an acknowledgement without a state is not a status.
            if "ok" in reply:
                _checked(self._request, reply)
            if "state" in reply:
                return reply

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Client:
    """A connection to one daemon. Requests are answered in order, one reply each."""

    def __init__(self, path=DEFAULT_SOCKET, timeout=2.0):
        self.path = path
        self.timeout = timeout
        self._channel = _LineChannel(path, timeout)

    def request(self, obj):
        """Send one request object; return its reply, or raise RequestRefused if "ok" is false."""
        self._channel.send(obj)
        return _checked(obj, self._channel.receive())

    def status(self):
        return self.request({"cmd": "status"})

    def set(self, roll, pitch, yaw):
        """Ask for the pose [roll, pitch, yaw] (rad). The reply says whether the daemon clamped it."""
        rpy = [float(roll), float(pitch), float(yaw)]
        if not all(math.isfinite(v) for v in rpy):
            raise ValueError("setpoint must be finite, got %r" % (rpy,))
        return self.request({"cmd": "set", "rpy": rpy})

    def trajectory(self, points, t0=None):
        """Send one trajectory: the daemon tracks a smooth interpolation of the points, holding the
        first before its time and the last after it; a new trajectory takes over from its own first
        point's time on, so overlapping chunks make one motion, and set() ends it.

        points: 1 to MAX_TRAJECTORY_POINTS of (t, (roll, pitch, yaw)) or {"t": t, "rpy": [r, p, y]},
        t in s relative to t0, strictly increasing, the first >= 0. t0: CLOCK_MONOTONIC s (Python's
        time.monotonic(), the clock of status "t"); None: when the daemon accepts the request.
        Returns the reply ({"points", "t0", "t_end", "clamped"}); raises RequestRefused when the
        daemon refuses (not enabled, a bad point), ValueError before sending points it would refuse.
        """
        encoded = []
        for i, point in enumerate(points):
            if isinstance(point, dict):
                t, rpy = point.get("t"), point.get("rpy")
            else:
                t, rpy = point
            try:
                t = float(t)
                rpy = [float(v) for v in rpy]
            except (TypeError, ValueError) as e:
                raise ValueError("trajectory point %d is not (t, (roll, pitch, yaw)): %r"
                                 % (i, point)) from e
            if len(rpy) != 3 or not all(math.isfinite(v) for v in [t] + rpy):
                raise ValueError("trajectory point %d needs a finite t and 3 finite angles, got %r"
                                 % (i, point))
            if i == 0 and t < 0:
                raise ValueError("trajectory point 0: t must be >= 0, got %r" % t)
            if encoded and not t > encoded[-1]["t"]:
                raise ValueError("trajectory point %d: t %r is not after the previous point's %r"
                                 % (i, t, encoded[-1]["t"]))
            encoded.append({"t": t, "rpy": rpy})
        if not 1 <= len(encoded) <= MAX_TRAJECTORY_POINTS:
            raise ValueError("a trajectory request holds 1 to %d points, got %d"
                             % (MAX_TRAJECTORY_POINTS, len(encoded)))
        request = {"cmd": "trajectory"}
        if t0 is not None:
            t0 = float(t0)
            if not math.isfinite(t0):
                raise ValueError("t0 must be finite, got %r" % t0)
            request["t0"] = t0
        request["points"] = encoded
        return self.request(request)

    def enable(self):
        return self.request({"cmd": "enable"})

    def disable(self):
        """While moving: the motion comes to rest, the drives damp, then stop (state disabling)."""
        return self.request({"cmd": "disable"})

    def stop(self):
        """Stops the drives at once (no ramp: the wrist goes limp)."""
        return self.request({"cmd": "stop"})

    def clear_fault(self):
        return self.request({"cmd": "clear_fault"})

    def subscribe(self, hz=50):
        """Iterate over status objects, hz per second, on a separate connection (this one stays free
        for requests). Close the returned Subscription (or use it in a with block) to stop."""
        if not (isinstance(hz, (int, float)) and math.isfinite(hz) and hz > 0):
            raise ValueError("hz must be a positive number, got %r" % (hz,))
        return Subscription(self.path, hz, self.timeout)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


SentChunk = collections.namedtuple("SentChunk", "at t0 points reply")
SentChunk.__doc__ = """One chunk send_chunks() sent: when (time.monotonic()), the policy's t0 and
points, and the daemon's reply."""


def send_chunks(client, policy, every=0.5, duration=None):
    """Run a policy that plans motion in chunks: every `every` s call policy(now) with now =
    time.monotonic() and send the (t0, points) it returns as one trajectory (client.trajectory).

    The calls are on an absolute monotonic schedule (start, start + every, ...): a slow policy or a
    late wake-up does not shift the later ones, and a call already overdue happens at once. Let
    each chunk overlap the next (it takes over from its own first point's time on) and reach past
    the next call, so the motion goes on seamlessly. Stops after `duration` s (no call at or after
    start + duration; None: no limit) or when the policy returns None. Returns the SentChunk list.
    Errors propagate (RequestRefused, DaemonUnreachable); the daemon then goes on with the last
    chunk it accepted: client.set() ends it.
    """
    if not (isinstance(every, (int, float)) and math.isfinite(every) and every > 0):
        raise ValueError("every must be a positive number of seconds, got %r" % (every,))
    sent = []
    start = time.monotonic()
    for k in itertools.count():
        due = start + k * every
        if duration is not None and due - start >= duration:
            break
        delay = due - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        now = time.monotonic()
        planned = policy(now)
        if planned is None:
            break
        t0, points = planned
        reply = client.trajectory(points, t0=t0)
        sent.append(SentChunk(now, t0, points, reply))
    return sent


def connect(path=DEFAULT_SOCKET, timeout=2.0):
    """Connect to the daemon at path; raises DaemonUnreachable when nothing answers there."""
    return Client(path, timeout)
