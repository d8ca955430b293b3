"""What `ppj serve` bounds by itself: the request rate per client, connections served at once, and the time a client
has to send a request.

The rate limit is ASGI middleware. The other two live in the HTTP protocol: uvicorn's `limit_concurrency` answers
requests beyond the connection bound with a plain-text 503, which the protocol here replaces with problem+json, and
uvicorn has no timeout for a request that never arrives in full (it only times out idle keep-alive connections), so
the protocol arms one timer per request, from the connection or the request's first byte to its last.
"""

from __future__ import annotations

import asyncio
import itertools
import math
import time
from typing import Any

import orjson

from .problems import PROBLEM_JSON, PROBLEM_TYPES, problem_response, problem_type

#: Paths never rate-limited: liveness and readiness probes must see the service as it is.
UNLIMITED_PATHS = frozenset({"/healthz"})
#: Client buckets kept at most; beyond, full buckets go first, then the longest unused.
MAX_BUCKETS = 65536


class RateLimit:
    """Pure ASGI middleware: a token bucket per client address, `rate` tokens a second up to `burst`.

    A request takes one token; without one it is answered 429 with Retry-After. A full bucket is the same as none,
    so pruning drops those first, and the table never holds more than `max_buckets` addresses.
    """

    def __init__(self, app: Any, rate: int, burst: int, max_buckets: int = MAX_BUCKETS) -> None:
        if rate <= 0 or burst < 1:
            raise ValueError(f"rate {rate} and burst {burst} must be positive")
        self.app = app
        self.rate = float(rate)
        self.burst = float(burst)
        self.max_buckets = max_buckets
        #: address -> (tokens, when they were counted); insertion order is the order of last use.
        self.buckets: dict[str, tuple[float, float]] = {}
        self.clock = time.monotonic

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http" or scope["path"] in UNLIMITED_PATHS:
            await self.app(scope, receive, send)
            return
        client = scope.get("client")
        address = client[0] if client else ""
        wait = self.take(address)
        if wait <= 0.0:
            await self.app(scope, receive, send)
            return
        retry = max(1, math.ceil(wait))
        response = problem_response(
            429,
            f"more than {int(self.rate)} requests per second (burst {int(self.burst)}) from this client;"
            f" retry after {retry} s",
            kind="rate-limited",
            instance=scope["path"],
            headers={"Retry-After": str(retry)},
            limit=int(self.rate),
            burst=int(self.burst),
        )
        await response(scope, receive, send)

    def take(self, address: str) -> float:
        """Takes a token for `address`: 0.0 if it had one, else the seconds until it will have one."""
        now = self.clock()
        buckets = self.buckets
        entry = buckets.pop(address, None)
        tokens = self.burst if entry is None else min(self.burst, entry[0] + (now - entry[1]) * self.rate)
        if tokens >= 1.0:
            buckets[address] = (tokens - 1.0, now)
            wait = 0.0
        else:
            buckets[address] = (tokens, now)
            wait = (1.0 - tokens) / self.rate
        if len(buckets) > self.max_buckets:
            self.prune(now)
        return wait

    def prune(self, now: float) -> None:
        """Down to three quarters of the bound: full buckets first, then the least recently used."""
        buckets = self.buckets
        for address in [a for a, (tokens, t) in buckets.items() if tokens + (now - t) * self.rate >= self.burst]:
            del buckets[address]
        excess = len(buckets) - self.max_buckets * 3 // 4
        if excess > 0:
            for address in list(itertools.islice(buckets, excess)):
                del buckets[address]


async def _busy(scope: dict[str, Any], receive: Any, send: Any) -> None:
    """The answer beyond the connection bound, in place of uvicorn's plain-text one; the connection then closes."""
    response = problem_response(
        503,
        "the server is serving as many connections as it is configured to (PPJ_MAX_CONNECTIONS); retry later",
        kind="overloaded",
        instance=scope.get("path"),
        headers={"Retry-After": "1", "Connection": "close"},
    )
    await response(scope, receive, send)


def protocol_class(request_timeout: float) -> type[asyncio.Protocol]:
    """uvicorn's httptools protocol with a request timeout and a problem+json 503 beyond the connection bound."""
    from uvicorn.protocols.http import httptools_impl
    from uvicorn.protocols.http.flow_control import service_unavailable

    base = httptools_impl.HttpToolsProtocol

    class Protocol(base):  # type: ignore[misc, valid-type]
        """A timer per request, armed on connecting or when a chunk of data leaves a request incomplete, and
        cancelled when the request is complete: a request that arrives in one piece costs no timer. A response
        being sent is never timed, so a slow reader of a large body is not cut off."""

        _request_timer: asyncio.TimerHandle | None = None
        _in_message = False
        _in_head = False
        _completed = 0

        def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
            super().connection_made(transport)
            self._request_timer = self.loop.call_later(request_timeout, self._timed_out)

        def connection_lost(self, exc: Exception | None) -> None:
            self._disarm()
            super().connection_lost(exc)

        def data_received(self, data: bytes) -> None:
            completed = self._completed
            super().data_received(data)
            # Still inside a request, or bytes that began none (stray line ends): the client has request_timeout.
            if (
                self._request_timer is None
                and (self._in_message or self._completed == completed)
                and not self.transport.is_closing()
            ):
                self._request_timer = self.loop.call_later(request_timeout, self._timed_out)

        def on_message_begin(self) -> None:
            self._in_message = self._in_head = True
            super().on_message_begin()

        def on_headers_complete(self) -> None:
            self._in_head = False
            super().on_headers_complete()

        def on_message_complete(self) -> None:
            self._in_message = False
            self._completed += 1
            self._disarm()
            super().on_message_complete()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            if self._in_message and not self.transport.is_closing():
                # A pipelined request still incomplete: its period starts now that the connection is its own.
                self._disarm()
                self._request_timer = self.loop.call_later(request_timeout, self._timed_out)

        def handle_websocket_upgrade(self) -> None:
            self._disarm()
            super().handle_websocket_upgrade()

        def _start_asgi_task(self, cycle: Any, app: Any) -> None:
            super()._start_asgi_task(cycle, _busy if app is service_unavailable else app)

        def _disarm(self) -> None:
            if self._request_timer is not None:
                self._request_timer.cancel()
                self._request_timer = None

        def _timed_out(self) -> None:
            self._request_timer = None
            transport = self.transport
            if transport.is_closing():
                return
            cycle = self.cycle
            if cycle is not None and cycle.response_started and not cycle.response_complete:
                # A pipelined request incomplete while a response is being sent: the response is not cut.
                self._request_timer = self.loop.call_later(request_timeout, self._timed_out)
                return
            # A 408 only for a request head under way, and only where no response is being sent on the connection.
            if self._in_head and (cycle is None or cycle.response_complete):
                transport.write(_timeout_response(self.server_state.default_headers, request_timeout))
            self.logger.info("Closed a connection whose request was not complete within %g s.", request_timeout)
            transport.close()

    Protocol.__name__ = Protocol.__qualname__ = "TimedHttpToolsProtocol"
    return Protocol


def _timeout_response(default_headers: list[tuple[bytes, bytes]], timeout: float) -> bytes:
    """The 408 written straight to the transport (no request cycle exists for a head that never completed)."""
    body = orjson.dumps(
        {
            "type": problem_type("request-timeout"),
            "title": PROBLEM_TYPES["request-timeout"][0],
            "status": 408,
            "detail": f"the request was not complete within {timeout:g} s (PPJ_REQUEST_TIMEOUT)",
        }
    )
    lines = [b"HTTP/1.1 408 Request Timeout\r\n"]
    lines += [name + b": " + value + b"\r\n" for name, value in default_headers]
    lines += [
        b"content-type: " + PROBLEM_JSON.encode() + b"\r\n",
        b"content-length: " + str(len(body)).encode() + b"\r\n",
        b"cache-control: no-store\r\n",
        b"connection: close\r\n\r\n",
        body,
    ]
    return b"".join(lines)
