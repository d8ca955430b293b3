"""Lean ASGI responses for sample bodies.

- `BodyResponse`: one bytes body (small responses, 304s, HEADs).
- `LargeResponse`: a body that takes one of the bounded slots for large responses while it is made and sent:
  either made whole first (`make`, then sent with Content-Length) or streamed piece by piece (`pieces`, an async
  iterator; its first piece is made before the head goes out, so a failure to generate is still a clean error).
  A client that leaves stops the making of the rest.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import AsyncGenerator, Awaitable, Callable
from typing import Any

Headers = list[tuple[bytes, bytes]]


class BodyResponse:
    def __init__(self, status: int, headers: Headers, body: bytes = b"") -> None:
        self.status = status
        self.headers = headers
        self.body = body

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await send({"type": "http.response.start", "status": self.status, "headers": self.headers})
        await send({"type": "http.response.body", "body": b"" if scope["method"] == "HEAD" else self.body})


class Slots:
    """At most `limit` holders at once; `take` never waits (a caller beyond the bound is refused)."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.held = 0

    def take(self) -> bool:
        if self.held >= self.limit:
            return False
        self.held += 1
        return True

    def give(self) -> None:
        self.held -= 1


class LargeResponse:
    def __init__(
        self,
        headers: Headers,
        slots: Slots,
        refuse: Callable[[], Exception],
        *,
        make: Callable[[], Awaitable[bytes]] | None = None,
        pieces: Callable[[], AsyncGenerator[Any, None]] | None = None,
    ) -> None:
        self.headers = headers
        self.slots = slots
        self.refuse = refuse
        self.make = make
        self.pieces = pieces

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if not self.slots.take():
            raise self.refuse()
        try:
            if self.make is not None:
                body = await self.make()
                headers = [*self.headers, (b"content-length", b"%d" % len(body))]
                await send({"type": "http.response.start", "status": 200, "headers": headers})
                await send({"type": "http.response.body", "body": body})
            else:
                assert self.pieces is not None
                await self._stream(self.pieces(), receive, send)
        finally:
            self.slots.give()

    async def _stream(self, pieces: AsyncGenerator[Any, None], receive: Any, send: Any) -> None:
        try:
            first = await anext(pieces)
        except StopAsyncIteration:
            first = b""
        await send({"type": "http.response.start", "status": 200, "headers": self.headers})
        gone = asyncio.Event()
        watcher = asyncio.ensure_future(_watch_disconnect(receive, gone))
        try:
            await send({"type": "http.response.body", "body": first, "more_body": True})
            async for piece in pieces:
                if gone.is_set():
                    return
                await send({"type": "http.response.body", "body": piece, "more_body": True})
            if not gone.is_set():
                await send({"type": "http.response.body", "body": b""})
        finally:
            watcher.cancel()
            with contextlib.suppress(Exception):
                await pieces.aclose()


async def _watch_disconnect(receive: Any, gone: asyncio.Event) -> None:
    """Set `gone` when the client goes away (for servers whose `send` does not raise then)."""
    bodies = 0
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            gone.set()
            return
        if message["type"] == "http.request" and not message.get("more_body", False):
            # The empty request body, which the route did not read. After it, ASGI's receive() blocks until the
            # client leaves; one that keeps answering would make this loop spin, so stop watching instead.
            bodies += 1
            if bodies > 1:
                return
