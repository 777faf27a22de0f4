"""bytewrist: the Python client of bytewristd, the ByteWrist controller daemon.

    import bytewrist
    with bytewrist.connect("/run/bytewrist/left.sock") as wrist:
        wrist.enable()
        wrist.set(0.0, 0.3, 0.0)

bytewrist.client is the blocking client (re-exported here), bytewrist.aio the asyncio one; both
speak the protocol of docs/protocol.md and raise the errors of bytewrist.protocol.
"""

from . import client as _client
from .client import *  # noqa: F401,F403  (the names of bytewrist.client.__all__)

__version__ = "0.1.0"

__all__ = list(_client.__all__)
