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

Errors are typed: DaemonUnreachable (no daemon, connection lost, no reply in time), RequestRefused
(the daemon answered "ok": false; .error says why, .reply holds the whole reply), ProtocolError (the
daemon's reply is not a JSON object). All derive from BytewristError.
"""

import json
import math
import os
import socket

__all__ = [
    "BytewristError",
    "DaemonUnreachable",
    "RequestRefused",
    "ProtocolError",
    "Client",
    "Subscription",
    "connect",
    "DEFAULT_SOCKET",
]

DEFAULT_SOCKET = os.environ.get("BYTEWRIST_SOCKET", "/run/bytewrist/bytewrist.sock")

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

    def enable(self):
        return self.request({"cmd": "enable"})

    def disable(self):
        return self.request({"cmd": "disable"})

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


def connect(path=DEFAULT_SOCKET, timeout=2.0):
    """Connect to the daemon at path; raises DaemonUnreachable when nothing answers there."""
    return Client(path, timeout)
