"""The asyncio client of bytewristd, for a policy running in an event loop: the calls of
bytewrist.client, awaited, on asyncio streams. Example::

    import asyncio, bytewrist.aio

    async def main():
        async with await bytewrist.aio.connect("/run/bytewrist/left.sock") as wrist:
            await wrist.enable()
            await wrist.set(0.0, 0.3, 0.0)
            async with await wrist.subscribe(hz=50) as stream:
                async for status in stream:
                    print(status["rpy_meas"])

    asyncio.run(main())

A timeout (s) bounds each connect and each reply; the errors are bytewrist's (DaemonUnreachable,
RequestRefused, ProtocolError). The event loop's clock is CLOCK_MONOTONIC, the daemon's.
"""

import asyncio
import time
from typing import Any, AsyncIterator, Awaitable, Callable, List, Mapping, Optional, Sequence, Union

from . import protocol
from .client import Plan, SentChunk
from .protocol import Address, DaemonUnreachable, Point, ProtocolError, Reply

__all__ = ["AsyncClient", "AsyncSubscription", "connect", "send_chunks"]


class _AsyncChannel:
    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, where: str,
                 timeout: float):
        self._reader, self._writer, self.path, self._timeout = reader, writer, where, timeout

    @classmethod
    async def open(cls, address: Address, timeout: float) -> "_AsyncChannel":
        family, target = protocol.socket_family(address)
        where = protocol.describe(address)
        try:
            if isinstance(target, tuple):
                opening = asyncio.open_connection(*target, limit=protocol.MAX_LINE)
            else:
                opening = asyncio.open_unix_connection(target, limit=protocol.MAX_LINE)
            reader, writer = await asyncio.wait_for(opening, timeout)
        except (OSError, asyncio.TimeoutError) as e:
            raise DaemonUnreachable("cannot connect to %s: %s" % (where, e or "timed out")) from e
        return cls(reader, writer, where, timeout)

    async def send(self, obj: Mapping[str, Any]) -> None:
        line = protocol.encode(obj)
        try:
            self._writer.write(line)
            await asyncio.wait_for(self._writer.drain(), self._timeout)
        except (OSError, asyncio.TimeoutError) as e:
            raise DaemonUnreachable("lost the connection to %s: %s" % (self.path, e)) from e

    async def receive(self) -> Reply:
        try:
            line = await asyncio.wait_for(self._reader.readuntil(b"\n"), self._timeout)
        except asyncio.TimeoutError as e:
            raise DaemonUnreachable("no reply from %s in time" % self.path) from e
        except asyncio.IncompleteReadError as e:
            raise DaemonUnreachable("%s closed the connection" % self.path) from e
        except asyncio.LimitOverrunError as e:
            raise ProtocolError("reply longer than %d bytes without a newline"
                                % protocol.MAX_LINE) from e
        except OSError as e:
            raise DaemonUnreachable("lost the connection to %s: %s" % (self.path, e)) from e
        return protocol.decode(line[:-1])

    async def close(self) -> None:
        self._writer.close()
        try:
            await self._writer.wait_closed()
        except OSError:
            pass


class AsyncSubscription:
    """Status objects at a fixed rate on a connection of their own: `async for`, then close()."""

    def __init__(self, channel: _AsyncChannel, request: Mapping[str, Any]):
        self._channel, self._request = channel, request

    def __aiter__(self) -> AsyncIterator[Reply]:
        return self

    async def __anext__(self) -> Reply:
        while True:
            reply = await self._channel.receive()
            if protocol.is_status(self._request, reply):
                return reply

    async def close(self) -> None:
        await self._channel.close()

    async def __aenter__(self) -> "AsyncSubscription":
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()


class AsyncClient:
    """A connection to one daemon (made by connect()). One request at a time: a lock keeps
    concurrent tasks' requests and replies paired."""

    def __init__(self, channel: _AsyncChannel, address: Address, timeout: float):
        self._channel, self.path, self.timeout = channel, address, timeout
        self._lock = asyncio.Lock()

    async def request(self, obj: Mapping[str, Any]) -> Reply:
        async with self._lock:
            await self._channel.send(obj)
            return protocol.checked(obj, await self._channel.receive())

    async def status(self) -> Reply:
        return await self.request({"cmd": "status"})

    async def set(self, roll: float, pitch: float, yaw: float,
                  ttl: Optional[float] = None) -> Reply:
        """As Client.set: ttl (s) has the wrist come to rest when no newer set comes within it."""
        return await self.request(protocol.set_request(roll, pitch, yaw, ttl))

    async def trajectory(self, points: Sequence[Point], t0: Optional[float] = None) -> Reply:
        """As bytewrist.Client.trajectory; t0 on time.monotonic() (= the event loop's clock)."""
        return await self.request(protocol.trajectory_request(points, t0))

    async def enable(self) -> Reply:
        return await self.request({"cmd": "enable"})

    async def disable(self) -> Reply:
        """While moving: the motion comes to rest, the drives damp, then stop (state disabling)."""
        return await self.request({"cmd": "disable"})

    async def stop(self) -> Reply:
        """Stops the drives at once (no ramp: the wrist goes limp)."""
        return await self.request({"cmd": "stop"})

    async def clear_fault(self) -> Reply:
        return await self.request({"cmd": "clear_fault"})

    async def subscribe(self, hz: float = 50) -> AsyncSubscription:
        """A status stream at hz on a new connection (this one stays free for requests)."""
        request = protocol.subscribe_request(hz)
        channel = await _AsyncChannel.open(self.path, self.timeout)
        await channel.send(request)
        return AsyncSubscription(channel, request)

    async def close(self) -> None:
        await self._channel.close()

    async def __aenter__(self) -> "AsyncClient":
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()


async def connect(path: Optional[Address] = None, timeout: float = 2.0,
                  wrist: Optional[str] = None) -> AsyncClient:
    """Connect to the daemon at path (Unix socket, or (host, port) of a TCP forward), or to the
    wrist instance `wrist`; with neither, to the default (as bytewrist.connect)."""
    tried = protocol.candidates(path, wrist)
    for address in tried:
        try:
            return AsyncClient(await _AsyncChannel.open(address, timeout), address, timeout)
        except DaemonUnreachable as e:
            if len(tried) == 1:
                raise
            last = e
    raise DaemonUnreachable("no daemon at %s (%s)" % (protocol.tried(tried), last))


AsyncPolicy = Callable[[float], Union[Plan, Awaitable[Plan]]]


async def send_chunks(client: AsyncClient, policy: AsyncPolicy, every: float = 0.5,
                      duration: Optional[float] = None) -> List[SentChunk]:
    """bytewrist.send_chunks for the event loop: policy(now) (a function or a coroutine function)
    every `every` s on an absolute time.monotonic() schedule, each (t0, points) it returns sent as
    one trajectory; other tasks run while it waits. Stops after `duration` s or at a None."""
    sent = []
    for due in protocol.schedule(every, duration):
        delay = due - time.monotonic()
        if delay > 0:
            await asyncio.sleep(delay)
        now = time.monotonic()
        planned = policy(now)
        if asyncio.iscoroutine(planned) or isinstance(planned, asyncio.Future):
            planned = await planned
        if planned is None:
            break
        t0, points = planned  # type: ignore[misc]
        sent.append(SentChunk(now, t0, points, await client.trajectory(points, t0=t0)))
    return sent
