"""What the in-process tests of the HTTP layer share: a small ASGI app whose paths behave well and badly, a
connection on a fake clock and transport around it, and h11 (a strict HTTP/1.1 client parser) to read what the
layer wrote."""

from __future__ import annotations

import asyncio
from typing import Any

import h11
import pytest

from ppj_service.fakenet import Client, FakeClockLoop
from ppj_service.problems import http_refusals
from ppj_service.protocol import Limits

REFUSALS = http_refusals(15.0, 65536, 1000, 65536)


@pytest.fixture(autouse=True)
def _shut_loops() -> Any:
    """Every fake loop a test made is shut after it (its sockets closed, its held tasks cancelled)."""
    yield
    FakeClockLoop.shut_all()


class App:
    """An ASGI app whose behaviour is its path; what it saw and raised is kept for the tests."""

    def __init__(self) -> None:
        self.scopes: list[dict[str, Any]] = []
        self.received: list[dict[str, Any]] = []
        self.raised: list[BaseException] = []
        self.release = asyncio.Event()

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        self.scopes.append(scope)
        try:
            name = "do_" + scope["path"].strip("/").replace("-", "_")
            await getattr(self, name, self.do_root)(scope, receive, send)
        except BaseException as exc:
            self.raised.append(exc)
            raise

    async def start(self, send: Any, status: int = 200, headers: Any = ((b"content-type", b"text/plain"),)) -> None:
        await send({"type": "http.response.start", "status": status, "headers": list(headers)})

    async def do_root(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        await send({"type": "http.response.body", "body": b"ok"})

    async def do_echo(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        message = await receive()
        self.received.append(message)
        await self.start(send)
        await send({"type": "http.response.body", "body": b"echo:" + message.get("body", b"")})

    async def do_host(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        host = [v for n, v in scope["headers"] if n == b"host"]
        await self.start(send)
        await send({"type": "http.response.body", "body": b"|".join(host)})

    async def do_stream(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        for piece in (b"one", b"", b"two", b"three"):
            await send({"type": "http.response.body", "body": piece, "more_body": True})
        await send({"type": "http.response.body", "body": b""})

    async def do_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"content-length", b"6")])
        await send({"type": "http.response.body", "body": b"abc", "more_body": True})
        await send({"type": "http.response.body", "body": b"def"})

    async def do_big(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        await send({"type": "http.response.body", "body": b"b" * 100_000})

    async def do_big_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"content-length", b"100000")])
        await send({"type": "http.response.body", "body": b"b" * 100_000})

    async def do_nocontent(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, 204, [(b"content-length", b"5"), (b"transfer-encoding", b"chunked")])
        await send({"type": "http.response.body", "body": b"hello"})

    async def do_notmodified(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, 304, [(b"etag", b'"x"'), (b"content-length", b"10")])
        await send({"type": "http.response.body", "body": b"0123456789"})

    async def do_notmodified_stream(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, 304, [(b"etag", b'"x"')])
        await send({"type": "http.response.body", "body": b"01234", "more_body": True})
        await send({"type": "http.response.body", "body": b"56789"})

    async def do_close(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"connection", b"Close")])
        await send({"type": "http.response.body", "body": b"bye"})

    async def do_keep(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"connection", b"keep-alive")])
        await send({"type": "http.response.body", "body": b"kept"})

    async def do_date(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"date", b"Thu, 01 Jan 1970 00:00:00 GMT")])
        await send({"type": "http.response.body", "body": b"d"})

    async def do_hold(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.release.wait()
        await self.do_root(scope, receive, send)

    async def do_wait_disconnect(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        self.received.append(await receive())
        self.received.append(await receive())  # http.disconnect once the client is gone
        await self.start(send)
        await send({"type": "http.response.body", "body": b"late"})

    async def do_after(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.do_root(scope, receive, send)
        self.received.append(await receive())  # after the response: http.disconnect at once
        self.received.append(await receive())

    async def do_slow_stream(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        for _ in range(4):
            await send({"type": "http.response.body", "body": b"x" * 10, "more_body": True})
            await self.release.wait()
        await send({"type": "http.response.body", "body": b""})

    async def do_empty(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        await send({"type": "http.response.body", "body": b""})

    async def do_raise_on_disconnect(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await receive()
        await receive()
        raise ValueError("the client left")

    # ---- an app that breaks the rules --------------------------------------------------------------------------

    async def bad_head(self, send: Any, status: Any, headers: Any) -> None:
        await send({"type": "http.response.start", "status": status, "headers": headers})
        await send({"type": "http.response.body", "body": b"bad"})

    async def do_crlf_value(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x-a", b"1\r\nx-injected: 2")])

    async def do_lf_value(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x-a", b"1\nHTTP/1.1 200 OK")])

    async def do_cr_value(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x-a", b"1\r")])

    async def do_nul_value(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x-a", b"1\x002")])

    async def do_bad_name(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x a", b"1")])

    async def do_colon_name(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x:a", b"1")])

    async def do_empty_name(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"", b"1")])

    async def do_str_header(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"x-a", "text")])

    async def do_status_1xx(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 103, [])

    async def do_status_big(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 600, [])

    async def do_status_text(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, "200", [])

    async def do_bad_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"content-length", b"3x")])

    async def do_upper_name(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"Content-Length", b"3")])

    async def do_signed_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"content-length", b"+3")])

    async def do_spaced_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"content-length", b" 3")])

    async def do_unicode_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"content-length", "\u0663".encode())])

    async def do_two_lengths(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"content-length", b"3"), (b"content-length", b"4")])

    async def do_same_lengths(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.bad_head(send, 200, [(b"content-length", b"3"), (b"content-length", b"3")])

    async def do_over_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"content-length", b"2")])
        await send({"type": "http.response.body", "body": b"12345"})

    async def do_over_length_later(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"content-length", b"4")])
        await send({"type": "http.response.body", "body": b"123", "more_body": True})
        await send({"type": "http.response.body", "body": b"45"})

    async def do_under_length(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send, headers=[(b"content-length", b"10")])
        await send({"type": "http.response.body", "body": b"12"})

    async def do_raise(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        raise ValueError("before the response")

    async def do_raise_after_start(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        raise ValueError("after the start")

    async def do_raise_mid_body(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        await send({"type": "http.response.body", "body": b"part", "more_body": True})
        raise ValueError("mid body")

    async def do_raise_after_end(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.do_root(scope, receive, send)
        raise ValueError("after the end")

    async def do_return_started(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)

    async def do_return_mid_body(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        await send({"type": "http.response.body", "body": b"part", "more_body": True})

    async def do_return_nothing(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        return None

    async def do_start_twice(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.start(send)
        await self.start(send)

    async def do_odd_message(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await send({"type": "http.response.trailers"})

    async def do_body_first(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await send({"type": "http.response.body", "body": b"x"})

    async def do_body_after_end(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        await self.do_root(scope, receive, send)
        await send({"type": "http.response.body", "body": b"again"})


def client(app: Any = None, **limits: Any) -> Client:
    """A connection on a new fake loop; `limits` are Limits fields."""
    return Client(FakeClockLoop(), app if app is not None else App(), REFUSALS, limits=Limits(**limits))


Answer = tuple[int, dict[str, str], bytes]


def parse(data: bytes, methods: list[str] | None = None, closed: bool = True) -> list[Answer]:
    """Every response in `data`, read with h11 as the client of requests with `methods` (GET where not given);
    interim responses are returned with status < 200. Raises h11's error on anything a strict client refuses,
    and AssertionError on bytes after a response that closes the connection."""
    conn = h11.Connection(h11.CLIENT)
    out: list[Answer] = []
    methods = list(methods or [])
    conn.receive_data(data)
    if closed:
        conn.receive_data(b"")
    while conn.trailing_data != (b"", True) or not out:
        method = methods.pop(0) if methods else "GET"
        conn.send(h11.Request(method=method, target="/", headers=[("host", "x")]))
        conn.send(h11.EndOfMessage())
        status, headers, body = 0, {}, b""
        while True:
            event = conn.next_event()
            if event is h11.NEED_DATA:
                assert status == 0 and not body, f"a response cut short: {data!r}"
                return out
            if isinstance(event, h11.InformationalResponse):
                out.append((event.status_code, {}, b""))
            elif isinstance(event, h11.Response):
                status = event.status_code
                headers = {n.decode(): v.decode() for n, v in event.headers}
            elif isinstance(event, h11.Data):
                body += event.data
            elif isinstance(event, h11.EndOfMessage):
                break
            elif isinstance(event, h11.ConnectionClosed):
                assert status == 0, "closed inside a response"
                return out
        out.append((status, headers, body))
        if conn.their_state is h11.MUST_CLOSE or conn.our_state is h11.MUST_CLOSE:
            rest = conn.trailing_data[0]
            assert rest == b"", f"bytes after a response that closes the connection: {rest!r}"
            return out
        if conn.their_state is not h11.DONE:
            return out
        conn.start_next_cycle()
    return out
