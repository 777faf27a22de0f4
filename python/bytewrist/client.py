"""The blocking client of bytewristd (Python standard library only).

The daemon serves newline-delimited JSON on a Unix stream socket: one request object per line, one
reply object per request, each with "ok" (and "error" when false). Angles are radians, rpy is
[roll, pitch, yaw]. Example::

    import bytewrist
    with bytewrist.connect("/run/bytewrist/left.sock") as wrist:
        wrist.enable()
        wrist.set(0.0, 0.3, 0.0)
        for status in wrist.subscribe(hz=50):
            print(status["rpy_meas"])

Time-stamped motion: ``wrist.trajectory([(0.0, (0, 0, 0)), (0.5, (0, 0.3, 0))], t0=time.monotonic()
+ 0.2)`` (times relative to t0 on CLOCK_MONOTONIC, the clock of status "t"); a policy that plans a
chunk every half second runs with ``send_chunks(wrist, policy, every=0.5, duration=10)``. A policy
in an asyncio program uses bytewrist.aio, the same calls awaited.

Errors are typed: DaemonUnreachable (no daemon, connection lost, no reply in time), RequestRefused
(the daemon answered "ok": false; .error says why, .reply holds the whole reply), ProtocolError (the
daemon's reply is not a JSON object). All derive from BytewristError.
"""

import socket
import time
from typing import Any, Callable, Iterator, List, Mapping, NamedTuple, Optional, Sequence, Tuple

from . import protocol
from .protocol import (DEFAULT_SOCKET, MAX_SETPOINT_TTL, MAX_TRAJECTORY_POINTS, Address,
                       BytewristError, DaemonUnreachable, Point, ProtocolError, Reply,
                       RequestRefused)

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
    "MAX_SETPOINT_TTL",
]


class _LineChannel:
    """One connection: sends request lines, reads reply lines."""

    def __init__(self, address: Address, timeout: float):
        family, target = protocol.socket_family(address)
        self.path = protocol.describe(address)
        self._buffer = b""
        try:
            self._sock = socket.socket(family, socket.SOCK_STREAM)
        except OSError as e:
            raise DaemonUnreachable("cannot create a socket: %s" % e) from e
        self._sock.settimeout(timeout)
        try:
            self._sock.connect(target)
        except (OSError, socket.timeout) as e:
            self._sock.close()
            raise DaemonUnreachable("cannot connect to %s: %s" % (self.path, e)) from e

    def send(self, obj: Mapping[str, Any]) -> None:
        line = protocol.encode(obj)
        try:
            self._sock.sendall(line)
        except (OSError, socket.timeout) as e:
            raise DaemonUnreachable("lost the connection to %s: %s" % (self.path, e)) from e

    def receive(self) -> Reply:
        while b"\n" not in self._buffer:
            if len(self._buffer) > protocol.MAX_LINE:
                raise ProtocolError("reply longer than %d bytes without a newline"
                                    % protocol.MAX_LINE)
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
        return protocol.decode(line)

    def close(self) -> None:
        self._sock.close()


class Subscription:
    """Status objects streamed at a fixed rate on a connection of their own; iterate, then close()."""

    def __init__(self, address: Address, hz: float, timeout: float):
        self._request = protocol.subscribe_request(hz)
        self._channel = _LineChannel(address, timeout)
        self._channel.send(self._request)

    def __iter__(self) -> Iterator[Reply]:
        return self

    def __next__(self) -> Reply:
        while True:
            reply = self._channel.receive()
            if protocol.is_status(self._request, reply):
                return reply

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Subscription":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Client:
    """A connection to one daemon. Requests are answered in order, one reply each."""

    def __init__(self, path: Optional[Address] = None, timeout: float = 2.0,
                 wrist: Optional[str] = None):
        """path: the daemon's socket (or (host, port)); wrist: the instance bytewrist@WRIST
        instead; neither: $BYTEWRIST_SOCKET, else /run/bytewrist/bytewrist.sock, else the one
        wrist's socket in /run/bytewrist if there is exactly one."""
        tried = protocol.candidates(path, wrist)
        for address in tried:
            try:
                self._channel = _LineChannel(address, timeout)
                break
            except DaemonUnreachable as e:
                if len(tried) == 1:
                    raise
                last = e
        else:
            raise DaemonUnreachable("no daemon at %s (%s)" % (protocol.tried(tried), last))
        self.path = address
        self.timeout = timeout

    def request(self, obj: Mapping[str, Any]) -> Reply:
        """Send one request object; return its reply, or raise RequestRefused if "ok" is false."""
        self._channel.send(obj)
        return protocol.checked(obj, self._channel.receive())

    def status(self) -> Reply:
        return self.request({"cmd": "status"})

    def set(self, roll: float, pitch: float, yaw: float, ttl: Optional[float] = None) -> Reply:
        """Ask for the pose [roll, pitch, yaw] (rad). The reply says whether the daemon clamped it.

        ttl (s, more than 0, at most MAX_SETPOINT_TTL): when no newer set comes within it, the
        wrist comes to rest and status says setpoint_expired; a stream of sets gives each a few
        of its periods (e.g. max(3 / rate, 0.2)). None: the pose is held until the next set."""
        return self.request(protocol.set_request(roll, pitch, yaw, ttl))

    def trajectory(self, points: Sequence[Point], t0: Optional[float] = None) -> Reply:
        """Send one trajectory: the daemon tracks a smooth interpolation of the points, holding the
        first before its time and the last after it; a new trajectory takes over from its own first
        point's time on, so overlapping chunks make one motion, and set() ends it.

        points: 1 to MAX_TRAJECTORY_POINTS of (t, (roll, pitch, yaw)) or {"t": t, "rpy": [r, p, y]},
        t in s relative to t0, strictly increasing, the first >= 0. t0: CLOCK_MONOTONIC s (Python's
        time.monotonic(), the clock of status "t"); None: when the daemon accepts the request.
        Returns the reply ({"points", "t0", "t_end", "clamped"}); raises RequestRefused when the
        daemon refuses (not enabled, a bad point), ValueError before sending points it would refuse.
        """
        return self.request(protocol.trajectory_request(points, t0))

    def enable(self) -> Reply:
        return self.request({"cmd": "enable"})

    def disable(self) -> Reply:
        """While moving: the motion comes to rest, the drives damp, then stop (state disabling)."""
        return self.request({"cmd": "disable"})

    def stop(self) -> Reply:
        """Stops the drives at once (no ramp: the wrist goes limp)."""
        return self.request({"cmd": "stop"})

    def clear_fault(self) -> Reply:
        return self.request({"cmd": "clear_fault"})

    def subscribe(self, hz: float = 50) -> Subscription:
        """Iterate over status objects, hz per second, on a separate connection (this one stays free
        for requests). Close the returned Subscription (or use it in a with block) to stop."""
        return Subscription(self.path, hz, self.timeout)

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SentChunk(NamedTuple):
    """One chunk send_chunks() sent: when (time.monotonic()), the policy's t0 and points, and the
    daemon's reply."""
    at: float
    t0: Optional[float]
    points: Sequence[Point]
    reply: Reply


# What a chunked policy returns for a call at time now: (t0, points), or None to stop.
Plan = Optional[Tuple[Optional[float], Sequence[Point]]]


def send_chunks(client: Client, policy: Callable[[float], Plan], every: float = 0.5,
                duration: Optional[float] = None) -> List[SentChunk]:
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
    sent = []
    for due in protocol.schedule(every, duration):
        delay = due - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        now = time.monotonic()
        planned = policy(now)
        if planned is None:
            break
        t0, points = planned
        sent.append(SentChunk(now, t0, points, client.trajectory(points, t0=t0)))
    return sent


def connect(path: Optional[Address] = None, timeout: float = 2.0,
            wrist: Optional[str] = None) -> Client:
    """Connect to the daemon at path (its Unix socket, or (host, port) of a TCP forward of it), or
    to the wrist instance `wrist` (bytewrist@WRIST: /run/bytewrist/WRIST.sock); with neither, to
    the default (Client); raises DaemonUnreachable, naming every path tried, when nothing answers."""
    return Client(path, timeout, wrist)
