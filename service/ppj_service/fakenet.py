"""The HTTP layer driven in-process, for its unit tests and its fuzzer: an event loop whose clock only moves when
told (`FakeClockLoop`), a transport that records what the connection writes and does (`FakeTransport`), and a
`Client` that feeds a connection bytes in the pieces asked for. Standard library and the layer only.

    loop = FakeClockLoop()
    client = Client(loop, app, refusals)
    client.send(b"GET / HTTP/1.1\\r\\nhost: x\\r\\n\\r\\n")
    client.settle()           # runs what is ready, without moving the clock
    client.advance(15.0)      # moves the clock, fires the timers due, settles
    client.output()           # every byte written, in order
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Iterable
from typing import Any, ClassVar

from .exchange import Refusal
from .protocol import HttpConnection, Limits, ServerState


class FakeClockLoop(asyncio.SelectorEventLoop):
    """An asyncio loop whose `time()` is a number the test moves: call_later, asyncio.timeout and sleep all follow
    it, so a timeout of minutes runs in no time. Run it only through `Client.settle` and `advance`, which never wait
    for the clock."""

    #: Every loop made and not yet shut, for `shut_all`.
    made: ClassVar[list[FakeClockLoop]] = []

    def __init__(self) -> None:
        super().__init__()
        FakeClockLoop.made.append(self)
        self.now = 1000.0
        self.errors: list[dict[str, Any]] = []
        self.set_exception_handler(lambda loop, context: self.errors.append(context))

    def time(self) -> float:
        return self.now

    def quiet(self) -> bool:
        """Nothing is ready to run (other than the caller) and no timer is due."""
        ready = self._ready  # type: ignore[attr-defined]  # asyncio.BaseEventLoop's queue of ready callbacks
        scheduled = self._scheduled  # type: ignore[attr-defined]
        return not ready and not (scheduled and scheduled[0].when() <= self.now)

    def next_timer(self) -> float:
        """When the earliest scheduled callback is due (infinity when none is)."""
        scheduled = self._scheduled  # type: ignore[attr-defined]
        return float(scheduled[0].when()) if scheduled else float("inf")

    def shut(self) -> None:
        """Cancels what is still pending (an app held forever), lets it finish, and closes the loop."""
        if self.is_closed():
            return
        tasks = asyncio.all_tasks(self)
        for task in tasks:
            task.cancel()
        if tasks:
            self.run_until_complete(asyncio.wait(tasks, timeout=1))
        self.close()

    @classmethod
    def shut_all(cls) -> None:
        while cls.made:
            cls.made.pop().shut()


class FakeTransport(asyncio.Transport):
    """Records writes and the calls a connection makes on its transport; closing calls connection_lost soon, as a
    real transport does."""

    def __init__(self, loop: asyncio.AbstractEventLoop, *, can_eof: bool = True) -> None:
        super().__init__()
        self.loop = loop
        self.protocol: asyncio.Protocol | None = None
        self.chunks: list[bytes] = []
        self.after_close: list[bytes] = []  # writes after close, abort or write_eof: a bug of the layer
        self.closed = False
        self.aborted = False
        self.eof_written = False
        self.reading = True
        self.can_eof = can_eof
        self.stuck = False  # a client that reads nothing: close() leaves the connection open, abort() ends it
        self.calls: list[str] = []

    def get_extra_info(self, name: str, default: Any = None) -> Any:
        return {"peername": ("127.0.0.2", 50000), "sockname": ("127.0.0.1", 8000)}.get(name, default)

    def write(self, data: bytes | bytearray | memoryview) -> None:
        (self.after_close if self.closed or self.eof_written else self.chunks).append(bytes(data))

    def writelines(self, list_of_data: Iterable[bytes | bytearray | memoryview]) -> None:
        for data in list_of_data:
            self.write(data)

    def can_write_eof(self) -> bool:
        return self.can_eof

    def write_eof(self) -> None:
        self.calls.append("write_eof")
        self.eof_written = True

    def is_closing(self) -> bool:
        return self.closed

    def pause_reading(self) -> None:
        self.calls.append("pause_reading")
        self.reading = False

    def resume_reading(self) -> None:
        self.calls.append("resume_reading")
        self.reading = True

    def is_reading(self) -> bool:
        return self.reading and not self.closed

    def _lose(self) -> None:
        if self.protocol is not None:
            protocol, self.protocol = self.protocol, None
            protocol.connection_lost(None)

    def close(self) -> None:
        self.calls.append("close")
        if not self.closed:
            self.closed = True
            if not self.stuck:
                self.loop.call_soon(self._lose)

    def abort(self) -> None:
        self.calls.append("abort")
        self.aborted = True
        self.closed = True
        if self.protocol is not None:
            self.loop.call_soon(self._lose)

    def get_write_buffer_size(self) -> int:
        return 0


class Client:
    """One connection of a ServerState on a FakeClockLoop, fed by hand."""

    def __init__(
        self,
        loop: FakeClockLoop,
        app: Any,
        refusals: dict[str, Refusal],
        *,
        limits: Limits | None = None,
        can_eof: bool = True,
        state: ServerState | None = None,
        connection: Callable[[ServerState], HttpConnection] = HttpConnection,
    ) -> None:
        self.loop = loop
        self.state = state or ServerState(app, limits or Limits(), refusals, count=self._count)
        self.counted: list[int] = []
        self.transport = FakeTransport(loop, can_eof=can_eof)

        async def make() -> HttpConnection:
            return connection(self.state)

        self.conn = loop.run_until_complete(make())
        self.transport.protocol = self.conn
        self.conn.connection_made(self.transport)

    def _count(self, status: int) -> None:
        self.counted.append(status)

    def send(self, data: bytes, *, settle: bool = True) -> None:
        """The client's bytes, as one read (dropped, as the kernel would, once the transport is closed)."""
        if not self.transport.closed and self.transport.protocol is not None:
            self.conn.data_received(data)
        if settle:
            self.settle()

    def send_pieces(self, data: bytes, cuts: Iterable[int]) -> None:
        """`data` cut at the offsets `cuts` (ascending), one read a piece, settling between them."""
        start = 0
        for cut in [*cuts, len(data)]:
            if cut > start:
                self.send(data[start:cut])
                start = cut

    def shut(self) -> None:
        """The client shuts down its sending side (a half-close); the transport closes if the layer says so."""
        if not self.transport.closed and self.transport.protocol is not None and not self.conn.eof_received():
            self.transport.close()
        self.settle()

    def reset(self) -> None:
        """The client is gone (a reset): the transport is lost at once."""
        if not self.transport.closed:
            self.transport.closed = True
            self.transport._lose()
        self.settle()

    def settle(self, rounds: int = 50) -> None:
        """Runs every callback and task that is ready, without moving the clock."""

        loop = self.loop

        async def spin() -> None:
            idle = 0
            for _ in range(rounds):
                await asyncio.sleep(0)
                idle = idle + 1 if loop.quiet() else 0
                if idle > 2:
                    return  # nothing ready and no timer due: the rest of the rounds would do nothing

        self.loop.run_until_complete(spin())

    def advance(self, seconds: float, step: float = 0.25) -> None:
        """Moves the clock by `seconds`, at most `step` at a time and to each timer's time exactly, firing the
        timers due at each stop."""
        loop = self.loop
        target = loop.now + seconds
        while loop.now < target:
            loop.now = min(target, loop.now + step, max(loop.next_timer(), loop.now))
            self.settle()

    def output(self) -> bytes:
        return b"".join(self.transport.chunks)

    def take(self) -> bytes:
        """The bytes written since the last take."""
        out = self.output()
        self.transport.chunks = []
        return out
