"""Running an ASGI app on the service's HTTP/1.1 layer: the listening socket, the app's lifespan, and the stop.

On SIGTERM or SIGINT the server stops accepting, closes idle connections, lets the responses under way finish
(a connection closes after its current response), and once `shutdown_timeout` has passed aborts whatever is still
open (stalled readers) and returns 0. A second signal cuts the wait short.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import signal
import time
from collections.abc import Callable
from typing import Any

from .exchange import Refusal
from .protocol import HttpConnection, Limits, ServerState

logger = logging.getLogger("ppj.http")


def _loop_factory() -> Callable[[], asyncio.AbstractEventLoop] | None:
    try:
        import uvloop
    except ImportError:
        return None
    return uvloop.new_event_loop


class _Lifespan:
    """The ASGI lifespan protocol, as far as the app supports it."""

    def __init__(self, app: Any) -> None:
        self.app = app
        self.inbox: asyncio.Queue[dict[str, Any]] = asyncio.Queue()
        self.outbox: asyncio.Queue[dict[str, Any]] = asyncio.Queue()
        self.task: asyncio.Task[None] | None = None
        self.supported = True

    async def _run(self) -> None:
        try:
            await self.app({"type": "lifespan", "asgi": {"version": "3.0"}, "state": {}}, self.inbox.get, self._send)
        except Exception:
            self.supported = False
            await self.outbox.put({"type": "lifespan.unsupported"})

    async def _send(self, message: dict[str, Any]) -> None:
        await self.outbox.put(message)

    async def startup(self) -> bool:
        self.task = asyncio.create_task(self._run())
        await self.inbox.put({"type": "lifespan.startup"})
        message = await self.outbox.get()
        if message["type"] == "lifespan.startup.failed":
            logger.error("The app failed to start: %s", message.get("message", ""))
            return False
        return True

    async def shutdown(self) -> None:
        if not self.supported or self.task is None or self.task.done():
            return
        await self.inbox.put({"type": "lifespan.shutdown"})
        with contextlib.suppress(Exception):
            await asyncio.wait_for(self.outbox.get(), timeout=5)


async def serve(
    app: Any,
    host: str,
    port: int,
    limits: Limits,
    refusals: dict[str, Refusal],
    *,
    shutdown_timeout: float,
    count: Callable[[int], None] | None = None,
    access_log: bool = False,
    ready: Callable[[], None] | None = None,
) -> int:
    """Serves until SIGTERM or SIGINT; returns 0 after a stop, 1 if the server could not start."""
    loop = asyncio.get_running_loop()
    lifespan = _Lifespan(app)
    if not await lifespan.startup():
        return 1
    state = ServerState(app, limits, refusals, count=count, access_log=access_log)
    try:
        server = await loop.create_server(lambda: HttpConnection(state), host, port, backlog=2048)
    except OSError as exc:
        logger.error("Could not listen on %s:%d: %s", host, port, exc)
        await lifespan.shutdown()
        return 1
    stop = asyncio.Event()
    signals = 0

    def on_signal() -> None:
        nonlocal signals
        signals += 1
        stop.set()

    handled = []
    for sig in (signal.SIGTERM, signal.SIGINT):
        with contextlib.suppress(NotImplementedError, RuntimeError, ValueError):
            loop.add_signal_handler(sig, on_signal)
            handled.append(sig)
    logger.info("Serving on http://%s:%d", host, port)
    if ready is not None:
        ready()
    try:
        await stop.wait()
        await _stop(server, state, shutdown_timeout, lambda: signals > 1)
    finally:
        for sig in handled:
            loop.remove_signal_handler(sig)
    await lifespan.shutdown()
    return 0


async def _stop(server: asyncio.Server, state: ServerState, deadline_s: float, forced: Callable[[], bool]) -> None:
    state.stopping = True
    server.close()
    for conn in list(state.connections):
        conn.shutdown()
    deadline = time.monotonic() + deadline_s
    if state.connections:
        logger.info("Stopping: waiting up to %g s for %d connection(s).", deadline_s, len(state.connections))
    while (state.connections or state.tasks) and time.monotonic() < deadline and not forced():
        await asyncio.sleep(0.05)
    if state.connections:
        logger.warning("Stop deadline: closing %d connection(s) still open.", len(state.connections))
        for conn in list(state.connections):
            conn.transport.abort()
    for task in list(state.tasks):
        task.cancel()
    if state.tasks:
        await asyncio.wait(list(state.tasks), timeout=1)
    await asyncio.sleep(0)


def run(app: Any, host: str, port: int, limits: Limits, refusals: dict[str, Refusal], **kwargs: Any) -> int:
    """`serve` in a new event loop (uvloop where installed)."""
    with asyncio.Runner(loop_factory=_loop_factory()) as runner:
        return runner.run(serve(app, host, port, limits, refusals, **kwargs))
