"""A lean ASGI response for sample bodies: one bytes body, or blocks sent one after the other.

Blocks may be memoryviews of the cached array (sent without a copy) or text blocks encoded in a worker thread
while the previous one is on its way. A HEAD request gets the same headers and no body.
"""

from __future__ import annotations

import asyncio
from collections.abc import Iterable, Iterator
from typing import Any

Headers = list[tuple[bytes, bytes]]

_END = object()


class BodyResponse:
    def __init__(
        self,
        status: int,
        headers: Headers,
        body: bytes = b"",
        *,
        blocks: Iterable[Any] | None = None,
        encode_in_thread: bool = False,
    ) -> None:
        self.status = status
        self.headers = headers
        self.body = body
        self.blocks = blocks
        self.encode_in_thread = encode_in_thread

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await send({"type": "http.response.start", "status": self.status, "headers": self.headers})
        if self.blocks is None or scope.get("method") == "HEAD":
            await send({"type": "http.response.body", "body": b"" if scope.get("method") == "HEAD" else self.body})
            return
        it: Iterator[Any] = iter(self.blocks)
        gone = asyncio.Event()
        watcher = asyncio.ensure_future(_watch_disconnect(receive, gone))
        try:
            if self.encode_in_thread:
                loop = asyncio.get_running_loop()
                while not gone.is_set() and (block := await loop.run_in_executor(None, next, it, _END)) is not _END:
                    await send({"type": "http.response.body", "body": block, "more_body": True})
            else:
                for block in it:
                    if gone.is_set():
                        break
                    await send({"type": "http.response.body", "body": block, "more_body": True})
        finally:
            watcher.cancel()
        if not gone.is_set():
            await send({"type": "http.response.body", "body": b""})


async def _watch_disconnect(receive: Any, gone: asyncio.Event) -> None:
    """Set `gone` when the client goes away, so that a long body stops being encoded and sent."""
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
