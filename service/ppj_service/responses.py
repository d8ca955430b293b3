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
        if self.encode_in_thread:
            loop = asyncio.get_running_loop()
            while (block := await loop.run_in_executor(None, next, it, _END)) is not _END:
                await send({"type": "http.response.body", "body": block, "more_body": True})
        else:
            for block in it:
                await send({"type": "http.response.body", "body": block, "more_body": True})
        await send({"type": "http.response.body", "body": b""})
