"""bytewrist: the Python client of bytewristd, the ByteWrist controller daemon.

    import bytewrist
    with bytewrist.connect("/run/bytewrist/left.sock") as wrist:
        wrist.enable()
        wrist.set(0.0, 0.3, 0.0)

bytewrist.client is the blocking client (re-exported here), bytewrist.aio the asyncio one; both
speak the protocol of docs/protocol.md and raise the errors of bytewrist.protocol.
"""

from .client import (DEFAULT_SOCKET, MAX_TRAJECTORY_POINTS, BytewristError, Client,
                     DaemonUnreachable, ProtocolError, RequestRefused, SentChunk, Subscription,
                     connect, send_chunks)

__version__ = "0.1.0"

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
