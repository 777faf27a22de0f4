"""The daemon's wire protocol, shared by the blocking client (bytewrist.client) and the asyncio one
(bytewrist.aio): request encoding with the checks the daemon would make, reply decoding, the
errors, and where a daemon is reached. No I/O here."""

import itertools
import json
import math
import os
import socket
import stat
import time
from typing import (Any, Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple,
                    Union)

__all__ = [
    "BytewristError",
    "DaemonUnreachable",
    "RequestRefused",
    "ProtocolError",
    "Address",
    "Point",
    "DEFAULT_SOCKET",
    "MAX_TRAJECTORY_POINTS",
    "MAX_SETPOINT_TTL",
    "wrist_socket",
]

DEFAULT_SOCKET = os.environ.get("BYTEWRIST_SOCKET", "/run/bytewrist/bytewrist.sock")
# Where the service's daemons serve their sockets: bytewrist@WRIST at RUN_DIRECTORY/WRIST.sock.
RUN_DIRECTORY = "/run/bytewrist"

# The most points a client puts in one trajectory request (the daemon takes at least this many).
MAX_TRAJECTORY_POINTS = 2000

# A set's longest time-to-live (s): one longer is no dead-man, the daemon refuses it.
MAX_SETPOINT_TTL = 10.0

# A reply longer than this is not something the daemon sends: treat it as a protocol error rather
# than buffering without bound.
MAX_LINE = 1 << 20

# Where the daemon is: the path of its Unix socket, or (host, port) of a TCP forward of it (e.g.
# `ssh -L 7000:/run/bytewrist/left.sock robot`, then ("127.0.0.1", 7000)).
Address = Union[str, "os.PathLike[str]", Tuple[str, int]]
# One trajectory point: (t, (roll, pitch, yaw)) or {"t": t, "rpy": [roll, pitch, yaw]}.
Point = Union[Tuple[float, Sequence[float]], Mapping[str, Any]]
Reply = Dict[str, Any]


class BytewristError(Exception):
    """Base of every error this package raises about the daemon."""


class DaemonUnreachable(BytewristError):
    """The daemon's socket cannot be reached, the connection broke, or no reply came in time."""


class RequestRefused(BytewristError):
    """The daemon answered the request with "ok": false."""

    def __init__(self, request: Mapping[str, Any], reply: Reply):
        self.request = request
        self.reply = reply
        self.error: str = reply.get("error", "refused without a reason")
        super().__init__("%s: %s" % (request.get("cmd", "request"), self.error))


class ProtocolError(BytewristError):
    """The daemon sent something that is not a newline-terminated JSON object."""


def socket_family(address: Address) -> Tuple[int, Union[str, Tuple[str, int]]]:
    """(AF_UNIX, path) or (AF_INET/AF_INET6, (host, port)) for an Address."""
    if isinstance(address, tuple):
        host, port = address
        if not isinstance(host, str) or not isinstance(port, int) or not 0 < port < 65536:
            raise ValueError("a TCP address is (host, port), got %r" % (address,))
        return (socket.AF_INET6 if ":" in host else socket.AF_INET), (host, port)
    return socket.AF_UNIX, os.fspath(address)


def wrist_socket(wrist: str) -> str:
    """The socket of the wrist instance WRIST (the service bytewrist@WRIST)."""
    if not wrist or "/" in wrist:
        raise ValueError("a wrist is an instance name such as 'left', got %r" % (wrist,))
    return os.path.join(RUN_DIRECTORY, wrist + ".sock")


def _is_socket(path: str) -> bool:
    try:
        return stat.S_ISSOCK(os.stat(path).st_mode)
    except OSError:
        return False


def candidates(address: Optional[Address], wrist: Optional[str],
               directory: str = RUN_DIRECTORY) -> List[Address]:
    """The addresses to try, in order: `address` or the wrist's socket when given; else
    $BYTEWRIST_SOCKET when set; else /run/bytewrist/bytewrist.sock, then, when that is no socket
    and exactly one socket is in /run/bytewrist, that one (a robot with one wrist finds it,
    whatever its instance is called)."""
    if address is not None:
        return [address]
    if wrist is not None:
        return [wrist_socket(wrist)]
    if os.environ.get("BYTEWRIST_SOCKET"):
        return [os.environ["BYTEWRIST_SOCKET"]]
    preferred = os.path.join(directory, "bytewrist.sock")
    out: List[Address] = [preferred]
    if _is_socket(preferred):
        return out
    try:
        served = sorted(os.path.join(directory, name) for name in os.listdir(directory)
                        if name.endswith(".sock") and _is_socket(os.path.join(directory, name)))
    except OSError:
        served = []
    if len(served) == 1:
        out.append(served[0])
    return out


def tried(addresses: Sequence[Address]) -> str:
    """"A, B or C": the addresses tried, for a message that names them."""
    names = [describe(a) for a in addresses]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


def describe(address: Address) -> str:
    return "%s:%d" % address if isinstance(address, tuple) else os.fspath(address)


def encode(request: Mapping[str, Any]) -> bytes:
    """One request line; ValueError for what JSON cannot carry (a NaN, an object)."""
    try:
        return (json.dumps(request, allow_nan=False, separators=(",", ":")) + "\n").encode()
    except (TypeError, ValueError) as e:
        raise ValueError("request cannot be sent as JSON: %s" % e) from e


def decode(line: bytes) -> Reply:
    """The object of one reply line (without its newline)."""
    try:
        reply = json.loads(line)
    except (UnicodeDecodeError, ValueError) as e:
        raise ProtocolError("reply is not JSON: %r" % line[:200]) from e
    if not isinstance(reply, dict):
        raise ProtocolError("reply is not a JSON object: %r" % line[:200])
    return reply


def checked(request: Mapping[str, Any], reply: Reply) -> Reply:
    """The reply of an accepted request; RequestRefused or ProtocolError otherwise."""
    ok = reply.get("ok")
    if ok is False:
        raise RequestRefused(request, reply)
    if ok is not True:
        raise ProtocolError('reply has no boolean "ok": %r' % (reply,))
    return reply


def set_request(roll: float, pitch: float, yaw: float,
                ttl: Optional[float] = None) -> Dict[str, Any]:
    rpy = [float(roll), float(pitch), float(yaw)]
    if not all(math.isfinite(v) for v in rpy):
        raise ValueError("setpoint must be finite, got %r" % (rpy,))
    request: Dict[str, Any] = {"cmd": "set", "rpy": rpy}
    if ttl is not None:
        if not (isinstance(ttl, (int, float)) and math.isfinite(ttl)
                and 0 < ttl <= MAX_SETPOINT_TTL):
            raise ValueError("ttl must be a number of seconds, more than 0 and at most %g, got %r"
                             % (MAX_SETPOINT_TTL, ttl))
        request["ttl"] = float(ttl)
    return request


def trajectory_request(points: Iterable[Point], t0: Optional[float] = None) -> Dict[str, Any]:
    """The trajectory request of points (see Client.trajectory); ValueError for a point the daemon
    would refuse, before anything is sent."""
    encoded: List[Dict[str, Any]] = []
    for i, point in enumerate(points):
        if isinstance(point, Mapping):
            t, rpy = point.get("t"), point.get("rpy")
        else:
            t, rpy = point
        try:
            t = float(t)  # type: ignore[arg-type]
            rpy = [float(v) for v in rpy]  # type: ignore[union-attr]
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
    request: Dict[str, Any] = {"cmd": "trajectory"}
    if t0 is not None:
        t0 = float(t0)
        if not math.isfinite(t0):
            raise ValueError("t0 must be finite, got %r" % t0)
        request["t0"] = t0
    request["points"] = encoded
    return request


def subscribe_request(hz: float) -> Dict[str, Any]:
    if not (isinstance(hz, (int, float)) and math.isfinite(hz) and hz > 0):
        raise ValueError("hz must be a positive number, got %r" % (hz,))
    return {"cmd": "subscribe", "hz": int(hz) if hz == int(hz) else hz}


def is_status(request: Mapping[str, Any], reply: Reply) -> bool:
    """For a subscription's stream: a refusal raises; an acknowledgement without a state is not a
    status."""
    if "ok" in reply:
        checked(request, reply)
    return "state" in reply


def schedule(every: float, duration: Optional[float]) -> Iterator[float]:
    """A chunked policy's absolute due times on time.monotonic(): start, start + every, ..., none
    at or after start + duration (None: no end). A late caller does not shift the later ones."""
    if not (isinstance(every, (int, float)) and math.isfinite(every) and every > 0):
        raise ValueError("every must be a positive number of seconds, got %r" % (every,))
    start = time.monotonic()
    for k in itertools.count():
        due = start + k * every
        if duration is not None and due - start >= duration:
            return
        yield due
