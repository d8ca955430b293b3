"""The HTTP layer under arbitrary bytes: one fuzz input is a byte string that says how to cut the rest into reads
and what the client does around them (half-close, reset, stop reading), fed to a connection over the fake transport
and clock (fakenet.py). `check` raises `Finding` when the layer breaks one of its promises:

- no exception escapes the connection, its callbacks or its tasks;
- nothing hangs: once the clock has passed every timeout, the connection is closed and no task is left;
- every byte written parses, response by response, under h11 (a strict HTTP/1.1 client parser), as answers to the
  requests whose heads the connection read, in order;
- nothing is written after a response that closes the connection (a refusal, `connection: close`), and nothing
  after the transport was closed.

Used by the fuzz test (tests/service/test_http_fuzz.py, a short seeded run) and by bench/http/fuzz.py (the long run,
under atheris where it is installed). Needs h11 (the dev extra).
"""

from __future__ import annotations

import asyncio
import logging
import random
from collections.abc import Iterator
from typing import Any

import h11

from .fakenet import Client, FakeClockLoop
from .problems import http_refusals
from .protocol import LINGER, HttpConnection, Limits, ServerState

LIMITS = Limits(request_timeout=1.0, keep_alive_timeout=1.0, send_timeout=1.0, max_head_bytes=2048)
REFUSALS = http_refusals(LIMITS.request_timeout, LIMITS.max_head_bytes, LIMITS.max_connections, 65536)
#: Clock time that passes every timer of LIMITS (and the linger).
SETTLE_S = LIMITS.request_timeout + LIMITS.keep_alive_timeout + 2 * LIMITS.send_timeout + LINGER + 1.0

#: Requests the fuzzers start from (each also a corpus entry): every form, framing and method the layer treats apart.
SEEDS = [
    b"GET / HTTP/1.1\r\nhost: a\r\n\r\n",
    b"HEAD /stream HTTP/1.1\r\nhost: a\r\n\r\nGET /stream HTTP/1.1\r\nhost: a\r\n\r\n",
    b"GET / HTTP/1.0\r\nconnection: keep-alive\r\n\r\nGET /stream HTTP/1.0\r\n\r\n",
    b"POST /echo HTTP/1.1\r\nhost: a\r\ncontent-length: 5\r\n\r\nhello",
    b"POST /echo HTTP/1.1\r\nhost: a\r\ntransfer-encoding: chunked\r\n\r\n3\r\nabc\r\n0\r\n\r\n",
    b"POST /echo HTTP/1.1\r\nhost: a\r\nexpect: 100-continue\r\ncontent-length: 3\r\n\r\nabc",
    b"POST / HTTP/1.1\r\nhost: a\r\nexpect: 100-continue\r\ncontent-length: 3\r\n\r\nabc",
    b"OPTIONS * HTTP/1.1\r\nhost: a\r\n\r\nGET http://a:1/x?y HTTP/1.1\r\nhost: b\r\n\r\n",
    b"GET / HTTP/1.1\r\nhost: a\r\nconnection: close\r\n\r\nGET / HTTP/1.1\r\nhost: a\r\n\r\n",
    b"GET / HTTP/1.1\r\nhost: a\r\nupgrade: websocket\r\nconnection: upgrade\r\n\r\n",
    b"GET /raise HTTP/1.1\r\nhost: a\r\n\r\nGET /bad HTTP/1.1\r\nhost: a\r\n\r\nGET /close HTTP/1.1\r\nhost: a\r\n\r\n",
    b"GET / HTTP/1.1\r\n\r\nGET / HTTP/1.1\r\nhost: a\r\nhost: b\r\n\r\n",
    b"\r\n\r\nGET /slow HTTP/1.1\r\nhost: a\r\nx: " + b"y" * 3000 + b"\r\n\r\n",
]


class Finding(AssertionError):
    """The layer broke a promise on this input."""


async def _app(scope: dict[str, Any], receive: Any, send: Any) -> None:
    """A small app whose paths do what the service's routes do, and some of what a broken app does."""
    path = scope["path"]
    body = (await receive())["body"] if path == "/echo" else b""
    if path == "/raise":
        raise ValueError("the app failed")
    headers = [(b"content-type", b"text/plain")]
    if path == "/bad":
        headers.append((b"x-bad", b"a\r\nx-injected: b"))
    elif path == "/close":
        headers.append((b"connection", b"close"))
    await send({"type": "http.response.start", "status": 200, "headers": headers})
    if path in ("/stream", "/slow"):
        for piece in (b"one", b"two"):
            await send({"type": "http.response.body", "body": piece, "more_body": True})
            if path == "/slow":
                await asyncio.sleep(0.3)  # on the fake clock
    await send({"type": "http.response.body", "body": b"ok:" + body})


class _Recording(HttpConnection):
    """The connection, recording the method of each request head it reads (what h11 needs to read the answers)."""

    def __init__(self, state: ServerState) -> None:
        super().__init__(state)
        self.methods: list[str] = []

    def on_headers_complete(self) -> None:
        super().on_headers_complete()
        if self._scope is not None:
            self.methods.append(self._scope["method"])


def decode(data: bytes) -> tuple[int, list[int], bytes]:
    """A fuzz input as (flags, cut offsets, the stream): byte 0 the flags, byte 1 the number of cuts (0..15), then
    two bytes a cut; the rest is what the client sends."""
    if len(data) < 2:
        return 0, [], data
    flags, n = data[0], data[1] & 15
    raw = data[2 : 2 + 2 * n]
    stream = data[2 + 2 * n :]
    cuts = sorted({int.from_bytes(raw[i : i + 2], "little") % (len(stream) + 1) for i in range(0, len(raw) - 1, 2)})
    return flags, cuts, stream


def encode(stream: bytes, flags: int = 0, cuts: tuple[int, ...] = ()) -> bytes:
    return bytes([flags, len(cuts)]) + b"".join(c.to_bytes(2, "little") for c in cuts) + stream


def check(loop: FakeClockLoop, data: bytes) -> int:
    """Runs one input; raises Finding on a broken promise. Returns the number of responses read."""
    flags, cuts, stream = decode(data)
    loop.errors.clear()
    client = Client(loop, _app, REFUSALS, limits=LIMITS, connection=_Recording, can_eof=not flags & 8)
    conn = client.conn
    assert isinstance(conn, _Recording)
    try:
        if flags & 1:
            conn.pause_writing()
        start = 0
        for i, cut in enumerate([*cuts, len(stream)]):
            if cut > start:
                client.send(stream[start:cut])
                start = cut
            if flags & 16 and i % 2:
                client.advance(0.6, step=0.3)  # a client that pauses between its reads
        if flags & 2:
            client.shut()
        if flags & 1:
            client.advance(0.5, step=0.25)
            conn.resume_writing()
            client.settle()
        if flags & 4:
            client.reset()
        client.advance(SETTLE_S, step=SETTLE_S)  # from timer to timer
    except Finding:
        raise
    except Exception as exc:
        raise Finding(f"an exception escaped the connection: {exc!r}") from exc
    if loop.errors:
        raise Finding(f"an error reached the loop: {loop.errors[0].get('message')} {loop.errors[0].get('exception')!r}")
    if not conn.gone or not client.transport.closed:
        raise Finding("the connection is still open after every timeout")
    if client.state.tasks or client.state.connections:
        raise Finding("a task or a connection is left after the close")
    if client.transport.after_close:
        raise Finding(f"written after the close: {client.transport.after_close[0][:80]!r}")
    if flags & 4 or client.transport.aborted:
        return 0  # a reset or an abort cuts a response short on purpose: nothing to parse
    return _parse(client.output(), conn.methods)


def _parse(data: bytes, methods: list[str]) -> int:
    conn = h11.Connection(h11.CLIENT)
    conn.receive_data(data)
    conn.receive_data(b"")
    answered = 0
    try:
        for method in _methods(methods):
            if conn.trailing_data == (b"", True):
                return answered
            conn.send(h11.Request(method=method, target="/", headers=[("host", "a")]))
            conn.send(h11.EndOfMessage())
            while not isinstance(event := conn.next_event(), h11.EndOfMessage):
                if event is h11.NEED_DATA or isinstance(event, h11.ConnectionClosed):
                    raise Finding(f"a response cut short: {data[-200:]!r}")
            answered += 1
            if conn.their_state is h11.MUST_CLOSE:
                if conn.trailing_data[0]:
                    raise Finding(f"bytes after a response that closes: {conn.trailing_data[0][:80]!r}")
                return answered
            conn.start_next_cycle()
    except h11.ProtocolError as exc:
        raise Finding(f"a response h11 refuses ({exc}): {data[:300]!r}") from exc
    return answered


def _methods(methods: list[str]) -> Iterator[str]:
    yield from methods
    while True:
        yield "GET"  # a refusal of a head never read whole: answered as to a GET, with its body


def quiet() -> None:
    """The layer's log is silent during a run: the app's failures here are on purpose, and thousands."""
    logging.getLogger("ppj.http").setLevel(logging.CRITICAL)


def mutate(rng: random.Random, data: bytes) -> bytes:
    """One random mutation of a fuzz input (the fallback engine where atheris is absent)."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(7)
        pos = rng.randrange(len(b) + 1)
        if op == 0 and b:
            b[min(pos, len(b) - 1)] = rng.randrange(256)
        elif op == 1:
            b[pos:pos] = bytes([rng.randrange(256)])
        elif op == 2 and b:
            del b[pos : pos + rng.randint(1, 8)]
        elif op == 3:
            b[pos:pos] = rng.choice((b"\r\n", b"\r", b"\n", b"\x00", b" ", b":", b",", b"0", b"9" * 12))
        elif op == 4:
            piece = rng.choice(SEEDS)
            b[pos:pos] = piece[rng.randrange(len(piece)) :]
        elif op == 5 and len(b) > 2:
            start = rng.randrange(len(b))
            b[pos:pos] = b[start : start + rng.randint(1, 64)]
        elif len(b) >= 2:
            b[0] = rng.randrange(32)
            b[1] = rng.randrange(16)
    return bytes(b)


def corpus() -> list[bytes]:
    """The seeds as fuzz inputs, whole and cut into pieces, under each client behaviour."""
    out = []
    for seed in SEEDS:
        for flags in (0, 1, 2, 4, 8, 16):
            out.append(encode(seed, flags))
        out.append(encode(seed, 0, tuple(range(1, min(len(seed), 15)))))
    return out


def random_run(runs: int, seed: int = 0) -> tuple[int, int]:
    """`runs` inputs from the seeded mutator over the corpus; returns (inputs, responses read). Raises Finding with
    the input that broke a promise in its message."""
    rng = random.Random(seed)
    quiet()
    loop = FakeClockLoop()
    pool = corpus()
    answered = 0
    try:
        for i in range(runs):
            data = pool[i] if i < len(pool) else mutate(rng, rng.choice(pool))
            try:
                answered += check(loop, data)
            except Finding as exc:
                raise Finding(f"{exc} (input {data!r})") from exc
            if i >= len(pool) and rng.random() < 0.05:
                pool.append(data)  # a crude memory of where the mutator has been
    finally:
        loop.shut()
    return runs, answered
