"""One request and its response on an HTTP/1.1 connection: the ASGI `receive` and `send` of one app call, and the
framing of the response (Content-Length, chunked for HTTP/1.1, close-delimited for HTTP/1.0, none for HEAD)."""

from __future__ import annotations

import asyncio
import dataclasses
import logging
from collections.abc import Callable
from http import HTTPStatus
from typing import Any, Protocol

logger = logging.getLogger("ppj.http")

STATUS_LINES = {s.value: b"HTTP/1.1 %d %s\r\n" % (s.value, s.phrase.encode()) for s in HTTPStatus}


class ClientDisconnected(OSError):
    """Raised by `send` once the client is gone (ASGI 2.4): the app stops making a body nobody reads."""


@dataclasses.dataclass(frozen=True)
class Refusal:
    """An answer the HTTP layer writes itself (no request reached the app, or none could)."""

    status: int
    body: bytes
    content_type: bytes = b"application/problem+json"
    headers: tuple[tuple[bytes, bytes], ...] = ()


class ParsedRequest:
    """A request as the connection parsed it: what the cycle that answers it starts from."""

    __slots__ = ("body", "keep_alive", "refuse", "scope")

    def __init__(self, scope: dict[str, Any], body: bytes, keep_alive: bool, refuse: str | None) -> None:
        self.scope = scope
        self.body = body
        self.keep_alive = keep_alive
        self.refuse = refuse


class Server(Protocol):
    """What a cycle needs of the server its connection belongs to (protocol.ServerState)."""

    refusals: dict[str, Refusal]
    stopping: bool
    count: Callable[[int], None]

    def date_header(self) -> bytes: ...


class Connection(Protocol):
    """What a cycle needs of the connection it runs on (protocol.HttpConnection)."""

    @property
    def state(self) -> Server: ...  # read-only here, so that HttpConnection's ServerState is one

    transport: asyncio.Transport
    gone: bool
    write_paused: bool

    async def drain(self) -> None: ...

    def response_done(self, cycle: Cycle) -> None: ...


class Cycle:
    """One request and its response: the ASGI `receive` and `send` of one app call."""

    __slots__ = (
        "_event", "_request_sent", "chunked", "complete", "conn", "head", "head_sent", "headers", "keep_alive",
        "length", "request", "scope", "status",
    )  # fmt: skip

    def __init__(self, conn: Connection, request: ParsedRequest) -> None:
        self.conn = conn
        self.request = request
        self.scope = request.scope
        self.keep_alive = request.keep_alive and not conn.state.stopping
        self.head = request.scope["method"] == "HEAD"
        self.status = 0
        self.headers: list[tuple[bytes, bytes]] = []
        self.head_sent = False
        self.chunked = False
        self.complete = False
        self.length: int | None = None
        self._request_sent = False
        self._event: asyncio.Event | None = None

    def disconnected(self) -> None:
        if self._event is not None:
            self._event.set()

    async def run(self, app: Any) -> None:
        conn = self.conn
        try:
            await app(self.scope, self.receive, self.send)
        except ClientDisconnected:
            pass
        except Exception as exc:
            if conn.gone:
                logger.debug("The client left during a response: %r", exc)
            elif not self.status:
                logger.error("Exception in the app", exc_info=exc)
                self._fail()
            elif self.complete:
                # The app answered it (its 500 handler) and raised it on for the server to log: the answer stands.
                logger.error("Exception in the app", exc_info=exc)
                self.keep_alive = False
            else:
                logger.error("Exception in the app after its response began", exc_info=exc)
                conn.transport.abort()
        else:
            if not self.complete and not conn.gone:
                logger.error("The app returned without completing its response")
                if self.head_sent:
                    conn.transport.abort()
                else:
                    self._fail()
        finally:
            conn.response_done(self)

    def _fail(self) -> None:
        refusal = self.conn.state.refusals["error"]
        self.status, self.keep_alive = refusal.status, False
        self.headers = [(b"content-type", refusal.content_type), (b"cache-control", b"no-store")]
        self._write(refusal.body, False)
        self.conn.state.count(refusal.status)

    async def receive(self) -> dict[str, Any]:
        if not self._request_sent:
            self._request_sent = True
            return {"type": "http.request", "body": self.request.body, "more_body": False}
        if not (self.complete or self.conn.gone):
            if self._event is None:
                self._event = asyncio.Event()
            await self._event.wait()
        return {"type": "http.disconnect"}

    async def send(self, message: dict[str, Any]) -> None:
        kind = message["type"]
        if kind == "http.response.start":
            if self.status:
                raise RuntimeError("http.response.start sent twice")
            self.status = message["status"]
            self.headers = list(message.get("headers", ()))
            return
        if kind != "http.response.body":
            raise RuntimeError(f"unexpected ASGI message {kind!r}")
        if not self.status or self.complete:
            raise RuntimeError("http.response.body without a response under way")
        conn = self.conn
        if conn.write_paused or conn.gone:
            await conn.drain()
        self._write(message.get("body", b""), message.get("more_body", False))

    def _write(self, body: bytes | memoryview, more: bool) -> None:
        transport = self.conn.transport
        if not self.head_sent:
            self.head_sent = True
            head = self._head(body, more)
            if self.head or (self.length == 0 and not body):
                transport.write(head)
            elif self.chunked:
                if body:
                    transport.write(head + b"%x\r\n" % len(body))
                    transport.write(body)
                    transport.write(b"\r\n")
                else:
                    transport.write(head)
            elif len(body) <= 65536:
                transport.write(head + body)
            else:
                transport.write(head)
                transport.write(body)
        elif body and not self.head:
            if self.chunked:
                transport.write(b"%x\r\n" % len(body))
                transport.write(body)
                transport.write(b"\r\n")
            else:
                transport.write(body)
        if not more:
            if self.chunked and not self.head:
                transport.write(b"0\r\n\r\n")
            self.complete = True
            if self._event is not None:
                self._event.set()

    def _head(self, body: bytes | memoryview, more: bool) -> bytes:
        status = self.status
        length: int | None = None
        parts = [STATUS_LINES.get(status, b"HTTP/1.1 %d \r\n" % status), self.conn.state.date_header()]
        for name, value in self.headers:
            if name == b"content-length":
                length = int(value)
                continue
            if name == b"connection":
                if value.lower() == b"close":
                    self.keep_alive = False
                continue
            if name == b"transfer-encoding":
                continue  # framing is this layer's choice
            parts += (name, b": ", value, b"\r\n")
        if length is not None:
            parts.append(b"content-length: %d\r\n" % length)
        elif status < 200 or status in (204, 304):
            pass
        elif not more:
            if not self.head:
                length = len(body)
                parts.append(b"content-length: %d\r\n" % length)
        elif self.head:
            pass  # RFC 9110 9.3.2: a HEAD answer may leave out the length a GET would send
        elif self.scope["http_version"] == "1.1":
            self.chunked = True
            parts.append(b"transfer-encoding: chunked\r\n")
        else:
            self.keep_alive = False  # HTTP/1.0 has no chunked coding: the close ends the body
        self.length = length
        if not self.keep_alive:
            parts.append(b"connection: close\r\n")
        elif self.scope["http_version"] == "1.0":
            parts.append(b"connection: keep-alive\r\n")
        parts.append(b"\r\n")
        return b"".join(parts)
