"""An HTTP/1.1 connection (RFC 9112) that runs an ASGI app, over asyncio's Protocol and httptools' parser.

The service owns this layer so that every bound it keeps is its own code over public APIs, not a subclass of a
server's internals. One connection serves its requests one at a time, in order (pipelined requests wait in a short
queue), and keeps these bounds:

- request timeout: a request must arrive whole within `request_timeout` of the connection or of its first byte
  (408 if a head was begun, then closed); a response being sent is never timed by it;
- head size: a head longer than `max_head_bytes` is answered 431 and the connection closed, counted as it arrives,
  so the parser never holds more than the bound plus one read;
- send timeout: a response whose client accepts no byte for `send_timeout` is abandoned and the connection aborted;
- keep-alive: an idle connection is closed after `keep_alive_timeout`;
- connection bound: requests on connections beyond `max_connections` are answered 503.

Framing follows the request: Content-Length when the app gives it or sends one piece; otherwise chunked for
HTTP/1.1 and close-delimited for HTTP/1.0. A client that half-closes after its request still gets its answer.
"""

from __future__ import annotations

import asyncio
import collections
import dataclasses
import logging
import time
import urllib.parse
from collections.abc import Callable
from email.utils import formatdate
from typing import Any, cast

import httptools

from .exchange import ClientDisconnected, Cycle, ParsedRequest, Refusal
from .heads import render_head
from .rules import WATCHED, check_head

logger = logging.getLogger("ppj.http")
access_logger = logging.getLogger("ppj.access")

#: Pieces a read is fed to the parser in while a head is open, so a head is measured within this many bytes.
HEAD_PIECE = 8192
#: Request bodies (this service reads none) are refused beyond this many bytes.
MAX_BODY_BYTES = 65536
#: Complete pipelined requests queued on one connection before it stops parsing and reading.
MAX_QUEUED = 8
#: Seconds a refused connection goes on reading (and dropping) what the client still sends, so that closing it does
#: not reset the connection before the client has read the refusal.
LINGER = 2.0


class _Stop(Exception):
    """Raised in a parser callback to stop parsing: the connection reads nothing more."""


@dataclasses.dataclass(frozen=True)
class Limits:
    request_timeout: float = 15.0
    keep_alive_timeout: float = 5.0
    send_timeout: float = 30.0
    max_head_bytes: int = 65536
    max_connections: int = 1000


class ServerState:
    """What the connections of one server share: the app, the bounds, the refusals, who is connected."""

    def __init__(
        self,
        app: Any,
        limits: Limits,
        refusals: dict[str, Refusal],
        *,
        count: Callable[[int], None] | None = None,
        access_log: bool = False,
        server: tuple[str, int] | None = None,
        allow: bytes = b"GET, HEAD",
    ) -> None:
        self.app = app
        self.allow = allow  # the Allow of the answer to OPTIONS * (RFC 9110 9.3.7)
        self.limits = limits
        self.refusals = refusals
        self.count = count or (lambda status: None)
        self.access_log = access_log
        self.server = server
        self.connections: set[HttpConnection] = set()
        self.tasks: set[asyncio.Task[None]] = set()
        self.stopping = False
        self._date = b""
        self._date_at = 0

    def date_header(self) -> bytes:
        now = int(time.time())
        if now != self._date_at:
            self._date_at = now
            self._date = b"date: " + formatdate(now, usegmt=True).encode() + b"\r\n"
        return self._date


class HttpConnection(asyncio.Protocol):
    def __init__(self, state: ServerState) -> None:
        self.state = state
        self.limits = state.limits
        self.loop = asyncio.get_running_loop()
        self.parser = httptools.HttpRequestParser(self)
        self.transport: asyncio.Transport  # set by connection_made, which asyncio calls first
        self.client: tuple[str, int] | None = None
        self.server: tuple[str, int] | None = state.server
        self.over_bound = False
        self.gone = False  # the transport is closed (by either side)
        self.closing = False  # no further request is read or served
        self.eof = False  # the client shut down its sending side
        self.queue: collections.deque[ParsedRequest] = collections.deque()
        self.cycle: Cycle | None = None
        self.paused_reading = False
        self.write_paused = False
        self.drained: asyncio.Future[None] | None = None
        self._request_timer: asyncio.TimerHandle | None = None
        self._idle_timer: asyncio.TimerHandle | None = None
        self._close_timer: asyncio.TimerHandle | None = None
        self._pending_refusal: str | None = None
        self._pending_scope: dict[str, Any] | None = None
        self.lingering = False
        self._last_close = False  # the last complete request closes the connection after its answer
        self._backlog: memoryview | None = None  # bytes read but not yet parsed (see _consume)
        # The request being parsed.
        self.in_message = False
        self.in_head = False
        self.head_bytes = 0
        self._url: list[bytes] = []
        self._headers: list[tuple[bytes, bytes]] = []
        self._watched: list[tuple[bytes, bytes]] = []  # the fields rules.check_head reads
        self._early: ParsedRequest | None = None  # queued at its head, its body still arriving
        self._body: list[bytes] = []
        self._body_bytes = 0
        self._scope: dict[str, Any] | None = None
        self._refuse: str | None = None
        self._upgrade = False

    # ---- connection ------------------------------------------------------------------------------------------

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = cast(asyncio.Transport, transport)  # a TCP server's protocol gets a Transport
        peer = transport.get_extra_info("peername")
        self.client = (str(peer[0]), int(peer[1])) if isinstance(peer, tuple) else None
        if self.server is None:
            sock = transport.get_extra_info("sockname")
            self.server = (str(sock[0]), int(sock[1])) if isinstance(sock, tuple) else None
        self.over_bound = len(self.state.connections) >= self.limits.max_connections
        self.state.connections.add(self)
        self._request_timer = self.loop.call_later(self.limits.request_timeout, self._request_timed_out)

    def connection_lost(self, exc: Exception | None) -> None:
        self.gone = self.closing = True
        self.state.connections.discard(self)
        for timer in (self._request_timer, self._idle_timer, self._close_timer):
            if timer is not None:
                timer.cancel()
        self.queue.clear()
        if self.cycle is not None:
            self.cycle.disconnected()
        if self.drained is not None and not self.drained.done():
            self.drained.set_result(None)

    def eof_received(self) -> bool:
        self.eof = True
        cycle = self.cycle
        if self._early is not None and cycle is not None and cycle.request is self._early and not cycle.head_sent:
            # The body its app waits for can never come (RFC 9112 6.3: incomplete, close): the app is let go.
            cycle.abandon()
            self.cycle = None
            self.queue.clear()
            return False
        # Closed when refusing or with nothing to answer; otherwise the sending side stays open for the answers to
        # the requests that arrived whole (a request still incomplete never will be: the close follows them).
        return not (self.lingering or (self.cycle is None and not self.queue))

    def pause_writing(self) -> None:
        self.write_paused = True

    def resume_writing(self) -> None:
        self.write_paused = False
        if self.drained is not None and not self.drained.done():
            self.drained.set_result(None)

    async def drain(self) -> None:
        """Waits until the client takes bytes again; a client that takes none for send_timeout is cut off."""
        while self.write_paused and not self.gone:
            self.drained = self.loop.create_future()
            try:
                async with asyncio.timeout(self.limits.send_timeout):
                    await self.drained
            except TimeoutError:
                logger.info("Closed a connection whose client read nothing for %g s.", self.limits.send_timeout)
                self.transport.abort()
                self.gone = True
        if self.gone:
            raise ClientDisconnected("the client is gone")

    def close(self) -> None:
        """Closes after what was written; a client that reads none of it is aborted after send_timeout."""
        self.closing = True
        if self.gone or self.lingering or self.transport.is_closing():
            return
        self.transport.close()
        if self._close_timer is None:
            self._close_timer = self.loop.call_later(self.limits.send_timeout, self.transport.abort)

    def shutdown(self) -> None:
        """The server is stopping: an idle connection closes now, a busy one after its current response."""
        if self.cycle is None:
            self.close()
        else:
            self.queue.clear()
            self.cycle.keep_alive = False
            self.closing = True

    # ---- reading ---------------------------------------------------------------------------------------------

    def data_received(self, data: bytes) -> None:
        if self.closing:
            return
        if self._idle_timer is not None:
            self._idle_timer.cancel()
            self._idle_timer = None
        self._consume(memoryview(data))

    def _consume(self, view: memoryview) -> None:
        """Feeds the parser, HEAD_PIECE bytes at a time; with MAX_QUEUED requests waiting, the rest is kept and
        reading paused, so a client that pipelines without reading holds a bounded number of parsed requests."""
        completed = len(self.queue) + (self.cycle is not None)
        try:
            pos = 0
            while pos < len(view):
                piece = view[pos : pos + HEAD_PIECE]
                self._feed(piece)
                pos += len(piece)
                if self.closing or self._pending_refusal:
                    return
                if len(self.queue) >= MAX_QUEUED and pos < len(view):
                    self._backlog = view[pos:]
                    break
        except httptools.HttpParserUpgrade:
            return  # on_message_complete has queued the request, marked to be refused or to close after it
        except httptools.HttpParserCallbackError as exc:
            if isinstance(exc.__context__, _Stop) or self.closing:
                return  # stopped after a refusal or a close (an answer has been or will be written)
            logger.debug("A request head the checks could not read: %r", exc.__context__)
            self._refuse_connection("malformed")
            return
        except httptools.HttpParserError:
            if self._last_close and not self.in_message:
                return  # bytes after a request that closes the connection (RFC 9112 9.6): not read, not answered
            self._refuse_connection("malformed")
            return
        if self.in_message and self._request_timer is None:
            self._request_timer = self.loop.call_later(self.limits.request_timeout, self._request_timed_out)
        elif (
            not self.in_message
            and len(self.queue) + (self.cycle is not None) == completed
            and self._request_timer is None
            and self.cycle is None
        ):
            # Bytes that began no request (stray line ends): the client still has request_timeout.
            self._request_timer = self.loop.call_later(self.limits.request_timeout, self._request_timed_out)
        if (len(self.queue) >= MAX_QUEUED or self._backlog is not None) and not self.paused_reading:
            self.transport.pause_reading()
            self.paused_reading = True

    def _feed(self, piece: memoryview) -> None:
        was_in_head = self.in_head
        self.parser.feed_data(piece)
        if was_in_head and self.in_head:
            self.head_bytes += len(piece)
            if self.head_bytes > self.limits.max_head_bytes:
                self._refuse_connection("head-too-large")

    def on_message_begin(self) -> None:
        if self.closing:
            raise _Stop  # nothing after a refusal or a close is read
        self.in_message = self.in_head = True
        self.head_bytes = 0
        self._url = []
        self._headers = []
        self._watched = []
        self._body = []
        self._body_bytes = 0
        self._refuse = None
        self._upgrade = False

    def on_url(self, url: bytes) -> None:
        self._url.append(url)

    def on_header(self, name: bytes, value: bytes) -> None:
        name = name.lower()
        self._headers.append((name, value))
        if name in WATCHED:
            self._watched.append((name, value))

    def on_headers_complete(self) -> None:
        self.in_head = False
        parser = self.parser
        raw = b"".join(self._url)
        method = parser.get_method().decode("ascii")
        version = parser.get_http_version()
        verdict = check_head(version, method, raw, self._watched, MAX_BODY_BYTES)
        if verdict is None or raw[:1] == b"/" or raw == b"*" or verdict.refuse is not None:
            raw_path, _, query = raw.partition(b"?")
        else:  # absolute form: its authority is the request's Host (RFC 9112 3.2.2)
            parsed = httptools.parse_url(raw)
            raw_path, query = parsed.path or b"/", parsed.query or b""
            self._headers = [(n, v) for n, v in self._headers if n != b"host"]
            self._headers.append((b"host", verdict.authority or b""))
        self._scope = {
            "type": "http",
            "asgi": {"version": "3.0", "spec_version": "2.4"},
            "http_version": version,
            "server": self.server,
            "client": self.client,
            "scheme": "http",
            "method": method,
            "root_path": "",
            "path": urllib.parse.unquote(raw_path.decode("latin-1")) if b"%" in raw_path else raw_path.decode(),
            "raw_path": raw_path,
            "query_string": query,
            "headers": self._headers,
        }
        if verdict is not None:
            self._refuse = verdict.refuse or ("options" if verdict.options else None)
        if parser.should_upgrade():
            # This service speaks HTTP/1.1 only: a WebSocket handshake is refused, any other upgrade ignored
            # (RFC 9110 7.8), and the connection closed after the answer since what follows is not HTTP.
            self._upgrade = True
            if self._refuse is None and any(n == b"upgrade" and b"websocket" in v.lower() for n, v in self._headers):
                self._refuse = "websocket"
        if verdict is not None and (verdict.refuse is not None or verdict.expect):
            # Answered from the head: a refusal at once (the body is not waited for), and a request that expects
            # 100-continue before its body is sent (RFC 9110 10.1.1) goes to the app now, which may answer it
            # without the body or ask for the body, and then gets 100 Continue.
            keep_alive = parser.should_keep_alive() and not self._upgrade
            request = ParsedRequest(self._scope, b"", keep_alive, self._refuse, complete=False, expect=verdict.expect)
            self._early = request
            self.queue.append(request)
            if self.cycle is None:
                self._next()

    def on_body(self, body: bytes) -> None:
        if self.closing:
            raise _Stop
        self._body_bytes += len(body)
        if self._body_bytes > MAX_BODY_BYTES:
            if self._early is not None:
                self._refuse_early("body-too-large")
            self._refuse = "body-too-large"
        elif self._refuse is None:
            self._body.append(body)

    def on_message_complete(self) -> None:
        self.in_message = False
        if self._request_timer is not None:
            self._request_timer.cancel()
            self._request_timer = None
        scope, self._scope = self._scope, None
        assert scope is not None
        keep_alive = self.parser.should_keep_alive() and not self._upgrade
        self._last_close = not keep_alive
        early, self._early = self._early, None
        if early is not None:
            early.body, early.keep_alive, early.complete = b"".join(self._body), keep_alive, True
            if self.cycle is not None and self.cycle.request is early:
                self.cycle.body_arrived()
            return
        request = ParsedRequest(scope, b"".join(self._body), keep_alive, self._refuse)
        self.queue.append(request)
        if self.cycle is None:
            self._next()

    # ---- serving ---------------------------------------------------------------------------------------------

    def _next(self) -> None:
        """Starts the next queued request, or settles the connection when none is left."""
        if self.gone:
            return
        if self._backlog is not None and not self.queue and not self.closing and self.cycle is None:
            backlog, self._backlog = self._backlog, None
            self._consume(backlog)  # may start the next request itself
            if self._backlog is None and len(self.queue) < MAX_QUEUED and self.paused_reading and not self.closing:
                self.paused_reading = False
                self.transport.resume_reading()
            return
        if self.paused_reading and self._backlog is None and len(self.queue) < MAX_QUEUED and not self.closing:
            self.paused_reading = False
            self.transport.resume_reading()
        if not self.queue:
            if self._pending_refusal and not self.closing:
                self._write_refusal(self._pending_refusal, self._pending_scope)
            elif (self.in_message or self._pending_refusal) and self.closing:
                # The last answer closes the connection: a refusal owed after it is not written (nothing follows
                # a close), and the request still arriving is read and dropped a while.
                self._linger()
            elif self.closing or self.eof:
                self.close()
            elif not self.in_message:
                self._idle_timer = self.loop.call_later(self.limits.keep_alive_timeout, self._idle_timed_out)
            elif self._request_timer is None:
                # A pipelined request still incomplete: its period starts now that the connection is its own.
                self._request_timer = self.loop.call_later(self.limits.request_timeout, self._request_timed_out)
            return
        request = self.queue.popleft()
        refuse = request.refuse
        if self.over_bound and refuse in (None, "options"):
            refuse = "overloaded"
        if refuse == "options":
            self._answer_options(request)
            return
        if refuse is not None:
            self.queue.clear()
            self._write_refusal(refuse, request.scope)
            return
        cycle = Cycle(self, request)
        self.cycle = cycle
        task = self.loop.create_task(cycle.run(self.state.app))
        self.state.tasks.add(task)
        task.add_done_callback(self.state.tasks.discard)

    def response_done(self, cycle: Cycle) -> None:
        if self.cycle is not cycle:
            return
        self.cycle = None
        if self.state.access_log:
            scope = cycle.scope
            client = f"{self.client[0]}:{self.client[1]}" if self.client else "-"
            query = "?" + scope["query_string"].decode("latin-1") if scope["query_string"] else ""
            access_logger.info(
                '%s - "%s %s%s HTTP/%s" %d', client, scope["method"], scope["path"], query,
                scope["http_version"], cycle.status,
            )  # fmt: skip
        if not cycle.keep_alive or not cycle.complete or not cycle.request.complete:
            # A request answered before its body arrived whole is not read on (RFC 9112 9.3): the close.
            self.closing = True
            self.queue.clear()
        self._next()

    def _answer_options(self, request: ParsedRequest) -> None:
        """`OPTIONS *` (RFC 9110 9.3.7): 200, the methods the server serves, and `Content-Length: 0`."""
        keep = request.keep_alive and request.complete and not self.state.stopping
        fields = [(b"allow", self.state.allow), (b"content-length", b"0")]
        if not keep:
            fields.append((b"connection", b"close"))
        elif request.scope["http_version"] == "1.0":
            fields.append((b"connection", b"keep-alive"))
        self.transport.write(render_head(200, fields, self.state.date_header()))
        self.state.count(200)
        if not keep:
            self.closing = True
            self.queue.clear()
        self._next()

    # ---- refusals and timers ---------------------------------------------------------------------------------

    def _refuse_connection(self, reason: str) -> None:
        """Refuses what is being read: now if no response is under way, else once the queued ones are sent."""
        if self.closing:
            return  # refused or closing already: one answer at most, and nothing after a close
        if self.paused_reading is False:
            self.transport.pause_reading()
            self.paused_reading = True
        if self._request_timer is not None:
            self._request_timer.cancel()
            self._request_timer = None
        # The request's method, once its head has been read, so that a HEAD is refused without a body.
        self._pending_scope = self._scope if self.in_message and not self.in_head else None
        if self.cycle is None and not self.queue:
            self._write_refusal(reason, self._pending_scope)
        else:
            self._pending_refusal = reason

    def _write_refusal(self, reason: str, scope: dict[str, Any] | None = None) -> None:
        refusal = self.state.refusals[reason]
        fields = [
            *refusal.headers,
            (b"content-type", refusal.content_type),
            (b"content-length", b"%d" % len(refusal.body)),
            (b"cache-control", b"no-store"),
            (b"connection", b"close"),
        ]
        head = render_head(refusal.status, fields, self.state.date_header())
        method = scope["method"] if scope else ""
        self.transport.write(head + (b"" if method == "HEAD" else refusal.body))
        self.state.count(refusal.status)
        logger.info("Refused a request: %s (%d).", reason, refusal.status)
        self._linger()

    def _linger(self) -> None:
        """Closes the sending side and goes on reading (and dropping) for LINGER s, so that the close does not
        reset the connection before the client has read the answer (RFC 9112 9.6)."""
        self.closing = True
        if self.gone or self.lingering:
            return
        if self.transport.can_write_eof():
            self.transport.write_eof()
            self.lingering = True
            if self.paused_reading:
                self.paused_reading = False
                self.transport.resume_reading()
            self._close_timer = self.loop.call_later(LINGER, self.transport.abort)
        else:
            self.close()

    def _refuse_early(self, reason: str) -> None:
        """The request queued at its head cannot complete (its body is too large or late): refused now if its
        cycle has not answered yet, else closed after the answer under way."""
        early, cycle = self._early, self.cycle
        if cycle is not None and early is not None and cycle.request is early:
            if cycle.head_sent:
                cycle.keep_alive = False
                return
            cycle.abandon()
            self.cycle = None
            self.queue.clear()
            self._write_refusal(reason, early.scope)
        elif early is not None and early.refuse is None:
            early.refuse = reason

    def _request_timed_out(self) -> None:
        self._request_timer = None
        if self.gone or self.closing:
            return
        cycle = self.cycle
        if cycle is not None and self._early is not None and cycle.request is self._early and not cycle.head_sent:
            logger.info("Refused a request whose body was not whole within %g s.", self.limits.request_timeout)
            self._refuse_early("timeout")
            return
        if cycle is not None:
            # A pipelined request incomplete while a response is being sent: the response is not cut.
            self._request_timer = self.loop.call_later(self.limits.request_timeout, self._request_timed_out)
            return
        logger.info("Closed a connection whose request was not complete within %g s.", self.limits.request_timeout)
        if self.in_head:
            self._write_refusal("timeout")
        else:
            self.close()

    def _idle_timed_out(self) -> None:
        self._idle_timer = None  # started with nothing under way, and cancelled by the next byte read
        self.close()
