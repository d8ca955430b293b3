"""Careless and hostile clients against real `ppj serve` processes on loopback: stalled readers of huge bodies (memory,
send timeout, SIGTERM), half-close, huge request heads, HTTP/1.0, HEAD of huge text bodies, If-None-Match lists,
pipelined requests whose client leaves, WebSocket handshakes, and the bound on large responses under way.

Every socket has a timeout and every loop a bound, so a server that keeps a connection open or never answers fails
the test instead of hanging it.
"""

from __future__ import annotations

import contextlib
import json
import signal
import socket
import threading
import time
from collections.abc import Iterator

import numpy as np
import pytest

import ppj

from .conftest import TEST_CACHE_BYTES, TEST_MAX_COUNT, LiveServer, decode, live_server

TIMEOUT = 30.0
HUGE = 16_777_216  # the default PPJ_MAX_COUNT: 256 MiB of float64 rows
MIB = 1 << 20


def _connect(port: int, timeout: float = TIMEOUT, rcvbuf: int | None = None) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.settimeout(timeout)
    s.connect(("127.0.0.1", port))
    return s


def _read_all(s: socket.socket, limit: int = 512 * MIB) -> bytes:
    """Everything until the server closes (a reset after its answer counts as closed)."""
    chunks, total = [], 0
    with contextlib.suppress(ConnectionResetError):
        while total < limit and (chunk := s.recv(1 << 20)):
            chunks.append(chunk)
            total += len(chunk)
    return b"".join(chunks)


def _split(answer: bytes) -> tuple[int, dict[str, str], bytes]:
    head, _, body = answer.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    headers = {k.strip().lower(): v.strip() for k, _, v in (ln.partition(":") for ln in lines[1:])}
    return int(lines[0].split()[1]), headers, body


def _dechunk(body: bytes) -> bytes:
    out, pos = bytearray(), 0
    while True:
        end = body.index(b"\r\n", pos)
        size = int(body[pos:end], 16)
        if size == 0:
            return bytes(out)
        out += body[end + 2 : end + 2 + size]
        pos = end + 2 + size + 2


def _rss(pid: int, field: str = "VmRSS") -> int:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise AssertionError(f"no {field} for {pid}")


def _read_some(s: socket.socket, n: int) -> int:
    got = 0
    while got < n:
        chunk = s.recv(min(65536, n - got))
        assert chunk, f"closed after {got} bytes"
        got += len(chunk)
    return got


def _closed_within(s: socket.socket, seconds: float) -> bool:
    """Whether the server closes the connection within `seconds`, draining what it had sent meanwhile."""
    s.settimeout(1.0)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            if not s.recv(1 << 20):
                return True
        except TimeoutError:
            continue
        except ConnectionResetError:
            return True
    return False


@pytest.fixture(scope="module")
def server() -> Iterator[LiveServer]:
    with live_server("--max-count", str(TEST_MAX_COUNT), "--cache-bytes", str(TEST_CACHE_BYTES)) as s:
        yield s


# ---- stalled readers: memory, send timeout, SIGTERM ------------------------------------------------------------


def _stall_readers(port: int, n: int, first_seed: int) -> list[socket.socket]:
    """n clients, each asking for a different 256 MiB body, reading 1 MiB of it and then nothing."""
    sockets = []
    for i in range(n):
        s = _connect(port, rcvbuf=64 << 10)
        s.sendall(
            f"GET /v1/samples?count={HUGE}&seed={first_seed + i}&dtype=float64&format=bin HTTP/1.1\r\n"
            "Host: x\r\n\r\n".encode()
        )
        _read_some(s, MIB)
        sockets.append(s)
    return sockets


def test_stalled_readers_of_huge_bodies_hold_no_memory_and_are_cut_off() -> None:
    send_timeout = 4
    with live_server("--cache-bytes", "64MiB", "--send-timeout", str(send_timeout)) as server:
        pid = server.process.pid
        for seed in range(3):  # warm up: a few small and medium responses, so idle is the serving figure
            assert server.get(f"/v1/samples?count=100000&seed={seed}&format=bin")[0] == 200
        idle = _rss(pid)
        sockets = _stall_readers(server.port, 6, first_seed=1000)
        try:
            peak = idle
            for _ in range(20):  # 2 s of samples while all six are stalled
                peak = max(peak, _rss(pid))
                time.sleep(0.1)
            info = server.info()
            assert info["streams"]["under_way"] == 6
            # A client that reads nothing for the send timeout is cut off.
            for s in sockets:
                assert _closed_within(s, send_timeout + 15), "a stalled reader was kept past the send timeout"
        finally:
            for s in sockets:
                s.close()
        peak = max(peak, _rss(pid, "VmHWM"))
        assert peak - idle <= 256 * MIB, f"RSS grew {(peak - idle) / MIB:.0f} MiB over idle {idle / MIB:.0f} MiB"
        assert server.get("/healthz")[0] == 200
        deadline = time.monotonic() + 10
        while server.info()["streams"]["under_way"] and time.monotonic() < deadline:
            time.sleep(0.1)
        assert server.info()["streams"]["under_way"] == 0


def test_sigterm_with_stalled_readers_exits_0_within_the_deadline() -> None:
    deadline = 3
    with live_server("--cache-bytes", "64MiB", "--shutdown-timeout", str(deadline), "--send-timeout", "600") as server:
        stalled = _stall_readers(server.port, 3, first_seed=2000)
        # And one client that reads steadily: its response can finish within the deadline, and does.
        steady = _connect(server.port)
        count = 1 << 19  # 4 MiB of float32 rows
        steady.sendall(f"GET /v1/samples?count={count}&seed=7&format=bin HTTP/1.1\r\nHost: x\r\n\r\n".encode())
        head = steady.recv(4096)
        assert head.startswith(b"HTTP/1.1 200 ")
        server.process.send_signal(signal.SIGTERM)
        body = bytearray(head.partition(b"\r\n\r\n")[2])
        while len(body) < count * 8:  # about 1.5 s at 3 MiB/s
            chunk = steady.recv(96 << 10)
            assert chunk, f"the steady reader was cut off after {len(body)} bytes"
            body += chunk
            time.sleep(0.03)
        assert np.array_equal(np.frombuffer(bytes(body), "<f4").reshape(-1, 2), ppj.generate(count, 7))
        assert server.process.wait(timeout=deadline + 15) == 0
        for s in [*stalled, steady]:
            assert _closed_within(s, 5)
            s.close()


# ---- half-close, HTTP/1.0, HEAD, If-None-Match ---------------------------------------------------------------


@pytest.mark.parametrize("count", [100, 300_000])
def test_a_half_closed_client_gets_its_answer_on_a_miss(server, count) -> None:
    seed = 7_000_000 + count  # a sequence nobody asked for: a miss
    with _connect(server.port) as s:
        s.sendall(f"GET /v1/samples?count={count}&seed={seed}&format=bin HTTP/1.1\r\nHost: x\r\n\r\n".encode())
        s.shutdown(socket.SHUT_WR)
        status, headers, body = _split(_read_all(s))
    assert status == 200
    assert int(headers["content-length"]) == len(body) == count * 8
    assert np.array_equal(decode("bin", "float32", body), ppj.generate(count, seed))


@pytest.mark.parametrize(("count", "framing"), [(70_000, "length"), (200_000, "close")])
def test_http_1_0_gets_a_body_it_can_read(server, count, framing) -> None:
    with _connect(server.port) as s:
        s.sendall(f"GET /v1/samples?count={count}&seed=3&format=json HTTP/1.0\r\n\r\n".encode())
        status, headers, body = _split(_read_all(s))
    assert status == 200
    assert "transfer-encoding" not in headers  # RFC 9112 6.1: no chunked coding to an HTTP/1.0 client
    if framing == "length":
        assert int(headers["content-length"]) == len(body)
    else:
        assert "content-length" not in headers and headers["connection"] == "close"
    assert np.array_equal(decode("json", "float32", body), ppj.generate(count, 3))


def test_http_1_0_keep_alive_is_honoured(server) -> None:
    with _connect(server.port) as s:
        for _ in range(2):
            s.sendall(b"GET /healthz HTTP/1.0\r\nConnection: keep-alive\r\n\r\n")
            data = b""
            while b"\r\n\r\n" not in data:
                data += s.recv(4096)
            status, headers, rest = _split(data)
            assert status == 200 and headers["connection"] == "keep-alive"
            while len(rest) < int(headers["content-length"]):
                rest += s.recv(4096)
        s.sendall(b"GET /healthz HTTP/1.0\r\n\r\n")  # without keep-alive: answered, then closed
        status, headers, _ = _split(_read_all(s))
        assert status == 200 and headers["connection"] == "close"


def test_head_of_a_huge_text_body_makes_nothing(server) -> None:
    before = server.info()["cache"]
    for fmt in ("json", "csv"):
        for _ in range(2):
            status, headers, body = server.get(f"/v1/samples?count={TEST_MAX_COUNT}&seed=5&format={fmt}", method="HEAD")
            assert status == 200 and body == b""
            assert "content-length" not in headers  # RFC 9110 9.3.2 allows leaving it out
            assert headers["etag"] == f'"pj-1-s5-o0-c{TEST_MAX_COUNT}-float32-{fmt}"'
    after = server.info()["cache"]
    assert after["generated_samples"] == before["generated_samples"]
    assert after["misses"] == before["misses"] and after["hits"] == before["hits"]


@pytest.mark.parametrize("template", [", {e}", '"x", , {e}', " ,\t, W/{e} ,"])
def test_if_none_match_lists_with_empty_elements(server, template) -> None:
    url = "/v1/samples?count=10&seed=11&format=bin"
    etag = server.get(url)[1]["etag"]
    status, headers, body = server.get(url, {"If-None-Match": template.format(e=etag)})
    assert status == 304 and body == b"" and headers["etag"] == etag


# ---- request heads ---------------------------------------------------------------------------------------------


def test_a_head_over_the_bound_is_refused_before_it_ends(server) -> None:
    with _connect(server.port) as s:
        # 80 KiB of a header that never ends: the server must answer without waiting for the rest.
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * (80 << 10))
        status, headers, body = _split(_read_all(s))
    assert status == 431
    assert headers["content-type"] == "application/problem+json"
    doc = json.loads(body)
    assert doc["status"] == 431 and "PPJ_MAX_HEAD_BYTES" in doc["detail"] and doc["limit"] == 64 << 10


def test_a_head_within_the_bound_is_served(server) -> None:
    headers = "".join(f"X-Pad-{i}: {'b' * 1000}\r\n" for i in range(56))  # about 57 KB of headers
    with _connect(server.port) as s:
        s.sendall(f"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n{headers}\r\n".encode())
        status, _, body = _split(_read_all(s))
    assert status == 200 and json.loads(body) == {"status": "ok"}


@pytest.mark.parametrize("megabytes", [10, 40, 80])
def test_huge_headers_are_refused_and_the_server_answers_meanwhile(server, megabytes) -> None:
    header = b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * (megabytes << 20) + b"\r\n\r\n"
    answer: list[bytes] = []
    with _connect(server.port) as s:

        def send() -> None:
            with contextlib.suppress(OSError):
                s.sendall(header)

        sender = threading.Thread(target=send)
        sender.start()
        try:
            assert server.get("/healthz")[0] == 200
            answer.append(_read_all(s))
        finally:
            s.shutdown(socket.SHUT_RDWR)
            sender.join(30)
    assert not sender.is_alive()
    if answer[0]:  # refused with 431, or closed
        status, _, body = _split(answer[0])
        assert status == 431 and json.loads(body)["status"] == 431
    assert server.get("/healthz")[0] == 200


# ---- pipelining, WebSocket -------------------------------------------------------------------------------------


def _responses_200(server: LiveServer) -> int:
    text = server.get("/metrics")[2].decode()
    line = next((ln for ln in text.splitlines() if ln.startswith('ppj_http_responses_total{code="200"}')), None)
    return int(float(line.rsplit(" ", 1)[1])) if line else 0


def test_pipelined_requests_whose_client_leaves_log_nothing_and_count_what_was_sent() -> None:
    with live_server("--max-count", str(TEST_MAX_COUNT), "--cache-bytes", str(TEST_CACHE_BYTES)) as server:
        url = f"/v1/samples?count={TEST_MAX_COUNT}&seed=12&format=bin"
        assert server.get(url)[0] == 200
        for _ in range(5):
            before = _responses_200(server)
            with _connect(server.port, rcvbuf=64 << 10) as s:
                s.sendall(f"GET {url} HTTP/1.1\r\nHost: x\r\n\r\n".encode() * 3)
                s.recv(4096)
                s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
            time.sleep(0.3)
            after = _responses_200(server)
            # The metrics request itself is one 200; of the three pipelined ones only the first began.
            assert after - before <= 2, (before, after)
        assert server.get("/healthz")[0] == 200
        server.process.send_signal(signal.SIGTERM)
        assert server.process.wait(timeout=30) == 0
        log = server.output()
    assert "Traceback" not in log and "Exception" not in log, log[-3000:]


def test_a_websocket_handshake_is_refused_with_problem_json(server) -> None:
    request = (
        b"GET /healthz HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
    )
    with _connect(server.port) as s:
        s.sendall(request)
        status, headers, body = _split(_read_all(s))
    assert 400 <= status < 500
    assert headers["content-type"] == "application/problem+json"
    doc = json.loads(body)
    assert doc["status"] == status and doc["type"] == "/docs#problem-websocket-refused"
    assert headers["connection"] == "close"


# ---- the bound on large responses ------------------------------------------------------------------------------


def test_large_responses_beyond_the_bound_get_503_and_small_ones_are_served() -> None:
    with live_server("--max-streams", "2", "--cache-bytes", "64MiB") as server:
        stalled = _stall_readers(server.port, 2, first_seed=3000)
        try:
            status, headers, body = server.get(f"/v1/samples?count={HUGE}&seed=1&format=bin")
            assert status == 503 and headers["retry-after"] == "1"
            doc = json.loads(body)
            assert doc["type"] == "/docs#problem-overloaded" and "PPJ_MAX_STREAMS" in doc["detail"]
            status, _, body = server.get("/v1/samples?count=100&seed=1&format=bin")
            assert status == 200 and np.array_equal(decode("bin", "float32", body), ppj.generate(100, 1))
        finally:
            for s in stalled:
                s.close()
        deadline = time.monotonic() + 20
        while server.get("/v1/samples?count=200000&seed=1&format=bin")[0] != 200:
            assert time.monotonic() < deadline, "large responses still refused after the stalled readers left"
            time.sleep(0.2)


def test_metrics_count_the_answers_of_the_http_layer(server) -> None:
    with _connect(server.port) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * (80 << 10))
        assert _split(_read_all(s))[0] == 431
    text = server.get("/metrics")[2].decode()
    assert 'ppj_http_responses_total{code="431"}' in text


@pytest.mark.parametrize(
    "target", ["/healthz", "/v1/samples?count=1024&seed=1", "/v1/samples?count=300000&format=bin", "/nowhere"]
)
def test_every_header_is_sent_once(server, target) -> None:
    with _connect(server.port) as s:
        s.sendall(f"GET {target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
        answer = _read_all(s)
    head = answer.partition(b"\r\n\r\n")[0].decode("latin-1").split("\r\n")[1:]
    names = [line.partition(":")[0].strip().lower() for line in head]
    assert len(names) == len(set(names)), head
    assert "date" in names and ("content-length" in names) != ("transfer-encoding" in names)


def test_many_pipelined_requests_are_all_answered_in_order(server) -> None:
    n = 300  # far more than the connection queues at once: the rest waits unparsed, reading paused
    requests = b"".join(
        f"GET /v1/samples?count=2&seed={i}&format=bin HTTP/1.1\r\nHost: x\r\n\r\n".encode() for i in range(n)
    )
    with _connect(server.port) as s:
        s.sendall(requests + b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        answer = _read_all(s)
    pieces = answer.split(b"HTTP/1.1 200 OK\r\n")[1:]
    assert len(pieces) == n + 1
    for i, piece in enumerate(pieces[:n]):
        body = piece.partition(b"\r\n\r\n")[2]
        assert np.array_equal(decode("bin", "float32", body), ppj.generate(2, i)), i
