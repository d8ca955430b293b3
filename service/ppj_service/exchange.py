"""One request and its response on an HTTP/1.1 connection: the ASGI `receive` and `send` of one app call, and the
framing of the response (Content-Length, chunked for HTTP/1.1, close-delimited for HTTP/1.0, none for HEAD, 204
and 304).

What the app sends is checked before a byte of it goes out: a status outside 200..599, a field name or value that
heads.render_head refuses, or a Content-Length that is not a number (or two that differ) is answered 500 instead.
A body longer than the app's Content-Length, or shorter at its end, aborts the connection: the next response on it
could otherwise be read as part of this one.
"""

from __future__ import annotations

import asyncio
import dataclasses
import logging
from collections.abc import Callable
from typing import Any, Protocol

from .heads import CONTINUE, BadHead, render_parts

logger = logging.getLogger("ppj.http")

#: The fields of an app's head that this layer reads or replaces rather than sends as they are.
_FRAMING = frozenset((b"content-length", b"connection", b"date", b"transfer-encoding"))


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

    __slots__ = ("body", "complete", "expect", "keep_alive", "refuse", "scope")

    def __init__(
        self,
        scope: dict[str, Any],
        body: bytes,
        keep_alive: bool,
        refuse: str | None,
        *,
        complete: bool = True,
        expect: bool = False,
    ) -> None:
        self.scope = scope
        self.body = body
        self.keep_alive = keep_alive
        self.refuse = refuse
        self.complete = complete  # False while the body of a request queued at its head is arriving
        self.expect = expect  # the client waits for 100 Continue before it sends the body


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
        "_continued", "_event", "_request_sent", "bodiless", "chunked", "complete", "conn", "dropped", "head",
        "head_sent", "headers", "keep_alive", "length", "request", "scope", "sent", "status",
    )  # fmt: skip

    def __init__(self, conn: Connection, request: ParsedRequest) -> None:
        self.conn = conn
        self.request = request
        self.scope = request.scope
        self.keep_alive = request.keep_alive and not conn.state.stopping
        self.head = request.scope["method"] == "HEAD"
        self.bodiless = self.head  # no content goes out: a HEAD answer, a 204 or a 304 (set with the head)
        self.status = 0
        self.headers: list[tuple[bytes, bytes]] = []
        self.head_sent = False
        self.chunked = False
        self.complete = False
        self.dropped = False  # the connection refused the request under this cycle: nothing more is written
        self.length: int | None = None  # the Content-Length sent, or None
        self.sent = 0  # body bytes sent
        self._request_sent = False
        self._continued = False
        self._event: asyncio.Event | None = None

    def disconnected(self) -> None:
        if self._event is not None:
            self._event.set()

    body_arrived = disconnected  # wakes a `receive` waiting for the body of a request queued at its head

    def abandon(self) -> None:
        """The connection answered the request itself (408, 413): the app's sends now raise ClientDisconnected."""
        self.dropped = True
        self.disconnected()

    async def run(self, app: Any) -> None:
        conn = self.conn
        try:
            await app(self.scope, self.receive, self.send)
        except ClientDisconnected:
            pass
        except Exception as exc:
            if conn.gone or self.dropped:
                logger.debug("The client left during a response: %r", exc)
            elif not self.status or not self.head_sent:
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
            if not self.complete and not conn.gone and not self.dropped:
                logger.error("The app returned without completing its response")
                if self.head_sent:
                    conn.transport.abort()
                else:
                    self._fail()
        finally:
            conn.response_done(self)

    def _fail(self) -> None:
        refusal = self.conn.state.refusals["error"]
        self.status, self.keep_alive, self.head_sent, self.length = refusal.status, False, False, None
        self.headers = [(b"content-type", refusal.content_type), (b"cache-control", b"no-store")]
        self._write(refusal.body, False)
        self.conn.state.count(refusal.status)

    async def receive(self) -> dict[str, Any]:
        request = self.request
        if not self._request_sent:
            if not request.complete:
                await self._await_body()
            if request.complete and not self.dropped:
                self._request_sent = True
                return {"type": "http.request", "body": request.body, "more_body": False}
        if not (self.complete or self.conn.gone or self.dropped):
            if self._event is None:
                self._event = asyncio.Event()
            await self._event.wait()
        return {"type": "http.disconnect"}

    async def _await_body(self) -> None:
        """The body of a request queued at its head: 100 Continue first if the client waits for it."""
        if self.request.expect and not self._continued and not self.head_sent and not self.conn.gone:
            self._continued = True
            self.conn.transport.write(CONTINUE)
        event = self._event = asyncio.Event()
        while not (self.request.complete or self.conn.gone or self.dropped):
            await event.wait()
            event.clear()
        self._event = None

    async def send(self, message: dict[str, Any]) -> None:
        kind = message["type"]
        if self.dropped:
            raise ClientDisconnected("the connection refused this request")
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
            try:
                head = self._head(body, more)
            except BadHead as exc:
                logger.error("The app's response head cannot be sent: %s", exc)
                self._fail()
                return
            self.head_sent = True
            if self.bodiless or not body:
                transport.write(head)
            elif self.chunked:
                transport.write(head + b"%x\r\n" % len(body))
                transport.write(body)
                transport.write(b"\r\n")
            else:
                self.sent = n = len(body)
                if self.length is not None and n > self.length:
                    self._broken("more than")
                if n <= 65536:
                    transport.write(head + body)
                else:
                    transport.write(head)
                    transport.write(body)
        elif body and not self.bodiless:
            if self.chunked:
                transport.write(b"%x\r\n" % len(body))
                transport.write(body)
                transport.write(b"\r\n")
            else:
                self.sent += len(body)
                if self.length is not None and self.sent > self.length:
                    self._broken("more than")
                transport.write(body)
        if not more:
            if self.chunked:
                transport.write(b"0\r\n\r\n")
            elif self.length is not None and self.sent != self.length and not self.bodiless:
                self._broken("less than")
            self.complete = True
            if self._event is not None:
                self._event.set()

    def _broken(self, what: str) -> None:
        """A body that breaks the Content-Length sent: the connection is aborted, since the bytes beyond it (or
        the next response, after a short one) would be read as part of another response."""
        self.conn.transport.abort()
        raise RuntimeError(f"the app sent {what} its content-length {self.length} ({self.sent} bytes)")

    def _head(self, body: bytes | memoryview, more: bool) -> bytes:
        status = self.status
        if type(status) is not int or not 200 <= status <= 599:
            raise BadHead(f"status {status!r} is not a final status (200..599)")
        length: int | None = None
        parts: list[bytes] = []  # name, b": ", value, b"\r\n" for each field sent
        date = self.conn.state.date_header()
        for name, value in self.headers:
            # Names are lowercase (ASGI; render_parts refuses others), so the framing fields are found as they are.
            if name not in _FRAMING:
                parts += (name, b": ", value, b"\r\n")
            elif name == b"content-length":
                if not value.isdigit():  # 1*DIGIT (RFC 9110 8.6); bytes.isdigit is ASCII digits only
                    raise BadHead(f"content-length {value!r} is not a decimal number")
                n = int(value)
                if length is not None and n != length:
                    raise BadHead(f"two content-length values, {length} and {n}")
                length = n
            elif name == b"connection":
                if b"close" in value.lower():
                    self.keep_alive = False
            elif name == b"date":
                date = b""  # the app's own Date (one only, RFC 9110 6.6.1)
                parts += (name, b": ", value, b"\r\n")
            # transfer-encoding: framing is this layer's choice
        if status == 204 or status == 304:
            self.bodiless = True
        if status == 204:
            length = None  # RFC 9110 8.6: no Content-Length on a 204 (the app sends no 1xx)
        elif length is not None or status == 304:
            pass
        elif not more:
            if not self.head or body:
                length = len(body)
        elif self.head:
            pass  # RFC 9110 9.3.2: a HEAD answer may leave out the length a GET would send
        elif self.scope["http_version"] == "1.1":
            self.chunked = True
            parts += (b"transfer-encoding", b": ", b"chunked", b"\r\n")
        else:
            self.keep_alive = False  # HTTP/1.0 has no chunked coding: the close ends the body
        if length is not None:
            parts += (b"content-length", b": ", b"%d" % length, b"\r\n")
        self.length = length
        if not self.keep_alive or not self.request.complete:
            parts += (b"connection", b": ", b"close", b"\r\n")
        elif self.scope["http_version"] == "1.0":
            parts += (b"connection", b": ", b"keep-alive", b"\r\n")
        return render_parts(status, parts, date)
