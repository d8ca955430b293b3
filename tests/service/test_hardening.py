"""What `ppj serve` bounds by itself, checked against real server processes on loopback: the request rate per client
(429 problem+json with Retry-After, probes exempt), connections served at once (503 problem+json), and the time a
client has to send a request (a stalled one is closed; a slow reader of a large response is not). Every socket has a
timeout, so a server that fails to close a connection fails the test instead of hanging it."""

from __future__ import annotations

import contextlib
import http.client
import json
import socket
import subprocess
import time
from collections.abc import Iterator

import numpy as np
import pytest

import ppj
from ppj_service import Settings, SettingsError, load_settings
from ppj_service.limits import RateLimit

from .conftest import TEST_CACHE_BYTES, TEST_MAX_COUNT, app_client, assert_problem, live_server, serve_command

REQUEST_TIMEOUT = 2
#: How much longer than the request timeout a stalled connection may stay open before the test fails.
MARGIN = 15.0


def _connect(port: int, timeout: float = REQUEST_TIMEOUT + MARGIN) -> socket.socket:
    return socket.create_connection(("127.0.0.1", port), timeout=timeout)


def _read_until_closed(s: socket.socket) -> bytes:
    """Everything the server sends until it closes; a reset after its answer counts as closed."""
    chunks = []
    with contextlib.suppress(ConnectionResetError):
        while chunk := s.recv(65536):
            chunks.append(chunk)
    return b"".join(chunks)


def _response_head(s: socket.socket) -> tuple[int, dict[str, str], bytes]:
    """The status and headers of one response; returns the bytes read past the head."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = s.recv(65536)
        assert chunk, f"closed before a response head: {data!r}"
        data += chunk
    head, _, rest = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    headers = {k.strip().lower(): v.strip() for k, _, v in (ln.partition(":") for ln in lines[1:])}
    return int(lines[0].split()[1]), headers, rest


def _read_body(s: socket.socket, headers: dict[str, str], rest: bytes) -> bytes:
    length = int(headers["content-length"])
    body = bytearray(rest)
    while len(body) < length:
        chunk = s.recv(min(65536, length - len(body)))
        assert chunk, f"closed after {len(body)} of {length} bytes"
        body += chunk
    return bytes(body)


# ---- rate limit ------------------------------------------------------------------------------------------------


def test_token_bucket_refills_at_the_rate_up_to_the_burst() -> None:
    limit = RateLimit(None, rate=10, burst=20)
    now = [100.0]
    limit.clock = lambda: now[0]
    assert all(limit.take("a") == 0.0 for _ in range(20))
    assert limit.take("a") == pytest.approx(0.1)
    assert limit.take("b") == 0.0  # buckets are per address
    now[0] += 0.11
    assert limit.take("a") == 0.0
    assert limit.take("a") > 0.0
    now[0] += 1000.0  # refills to the burst, not beyond
    assert sum(limit.take("a") == 0.0 for _ in range(25)) == 20


def test_bucket_table_stays_bounded_under_many_addresses() -> None:
    limit = RateLimit(None, rate=1, burst=2, max_buckets=100)
    now = [0.0]
    limit.clock = lambda: now[0]
    for i in range(5000):
        limit.take(f"10.0.{i // 256}.{i % 256}")
        assert len(limit.buckets) <= 100
        now[0] += 0.001
    # The most recently used (and limited) addresses are kept: the newest client is still counted.
    limit.take("10.0.19.135")
    assert limit.take("10.0.19.135") > 0.0


def test_rate_limited_answer_through_the_app() -> None:
    with app_client(rate_limit=1, rate_burst=3) as client:
        statuses = [client.get("/v1/samples?count=1").status_code for _ in range(6)]
        assert statuses[:3] == [200, 200, 200]
        assert 429 in statuses
        r = client.get("/v1/info")
        body = assert_problem(r, 429)
        assert body["type"] == "/docs#problem-rate-limited"
        assert (body["limit"], body["burst"]) == (1, 3)
        assert "1 requests per second" in body["detail"] and "burst 3" in body["detail"]
        assert int(r.headers["retry-after"]) >= 1
        assert r.headers["cache-control"] == "no-store"
        assert all(client.get("/healthz").status_code == 200 for _ in range(10))  # probes are never limited


def test_no_rate_limit_by_default() -> None:
    with app_client() as client:
        assert all(client.get("/v1/info").status_code == 200 for _ in range(200))
        assert "429" not in client.get("/openapi.json").json()["paths"]["/v1/samples"]["get"]["responses"]


def test_rate_limit_is_documented_when_set() -> None:
    with app_client(rate_limit=100) as client:
        responses = client.get("/openapi.json").json()["paths"]["/v1/samples"]["get"]["responses"]
        assert "100 requests a second" in responses["429"]["description"]


def test_burst_over_the_limit_gets_429_then_serves_again() -> None:
    with live_server("--rate-limit", "5", "--rate-burst", "5", "--max-count", "1000") as server:
        conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
        try:
            answers = []
            for _ in range(40):  # all 40 within 7 s would be needed to stay under 5/s with a burst of 5
                conn.request("GET", "/v1/samples?count=4&seed=3&format=bin")
                r = conn.getresponse()
                answers.append((r.status, {k.lower(): v for k, v in r.getheaders()}, r.read()))
            statuses = [a[0] for a in answers]
            assert set(statuses) <= {200, 429}, statuses
            assert statuses[:5] == [200] * 5
            limited = [a for a in answers if a[0] == 429]
            assert limited, statuses
            status, headers, body = limited[-1]
            assert headers["content-type"] == "application/problem+json"
            doc = json.loads(body)
            assert doc["status"] == 429 and doc["limit"] == 5 and "5 requests per second" in doc["detail"]
            retry = int(headers["retry-after"])
            assert 1 <= retry <= 5
            # The probe answers while the client is limited.
            conn.request("GET", "/healthz")
            r = conn.getresponse()
            assert r.status == 200 and json.loads(r.read())["status"] == "ok"
        finally:
            conn.close()
        time.sleep(retry + 0.5)
        status, _, body = server.get("/v1/samples?count=4&seed=3&format=bin")
        assert status == 200
        assert np.array_equal(np.frombuffer(body, "<f4").reshape(-1, 2), ppj.generate(4, 3))
        status, _, text = server.get("/metrics")
        assert status == 200
        assert 'ppj_http_responses_total{code="429"}' in text.decode()


# ---- request timeout -------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def timed() -> Iterator[object]:
    with live_server(
        "--request-timeout",
        str(REQUEST_TIMEOUT),
        "--max-count",
        str(TEST_MAX_COUNT),
        "--cache-bytes",
        str(TEST_CACHE_BYTES),
    ) as s:
        yield s


@pytest.mark.parametrize(
    "partial",
    [b"GET /v1/samples?count=1", b"GET /healthz HTTP/1.1\r\nHost: x\r\n", b"\r\n\r\n"],
    ids=["mid-request-line", "mid-headers", "stray-line-ends"],
)
def test_stalled_partial_request_is_closed(timed, partial: bytes) -> None:
    with _connect(timed.port) as s:
        s.sendall(partial)
        answer = _read_until_closed(s)  # a socket timeout here means the server kept the connection
    if partial.strip():
        assert answer.startswith(b"HTTP/1.1 408 "), answer[:200]
        head, _, body = answer.partition(b"\r\n\r\n")
        assert b"content-type: application/problem+json" in head.lower()
        doc = json.loads(body)
        assert doc["status"] == 408 and "PPJ_REQUEST_TIMEOUT" in doc["detail"]
    else:
        assert answer == b"", answer[:200]  # no request began: closed without an answer


def test_connection_that_sends_nothing_is_closed(timed) -> None:
    with _connect(timed.port) as s:
        assert _read_until_closed(s) == b""


def test_trickled_request_is_closed_though_bytes_keep_coming(timed) -> None:
    # One byte every 0.2 s of a request head that never ends: each byte must not restart the clock.
    with _connect(timed.port, timeout=0.2) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nX-Pad: ")
        deadline = time.monotonic() + REQUEST_TIMEOUT + MARGIN
        answer = b""
        closed = False
        while time.monotonic() < deadline and not closed:
            try:
                s.sendall(b"a")
            except OSError:
                closed = True
                break
            try:
                chunk = s.recv(65536)
            except TimeoutError:
                continue
            except ConnectionResetError:
                closed = True
                break
            answer += chunk
            closed = chunk == b""
        assert closed, "the server kept a trickling request open"
        assert answer == b"" or answer.startswith(b"HTTP/1.1 408 "), answer[:200]


def test_stall_after_a_complete_request_on_a_kept_alive_connection(timed) -> None:
    with _connect(timed.port) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        status, headers, rest = _response_head(s)
        assert status == 200
        _read_body(s, headers, rest)
        s.sendall(b"GET /v1/info HTTP/1.1\r\nHo")
        answer = _read_until_closed(s)
        assert answer.startswith(b"HTTP/1.1 408 "), answer[:200]


def test_keep_alive_connection_outlives_the_request_timeout(timed) -> None:
    # Complete requests, spaced so the connection stays open well past the request timeout.
    with _connect(timed.port) as s:
        for i in range(4):
            if i:
                time.sleep(REQUEST_TIMEOUT * 0.75)
            s.sendall(b"GET /v1/samples?count=8&seed=9&format=bin HTTP/1.1\r\nHost: x\r\n\r\n")
            status, headers, rest = _response_head(s)
            assert status == 200
            body = _read_body(s, headers, rest)
            assert np.array_equal(np.frombuffer(body, "<f4").reshape(-1, 2), ppj.generate(8, 9))


def test_slow_reader_of_a_large_body_is_not_cut_off(timed) -> None:
    count = TEST_MAX_COUNT  # 32 MiB of float32 rows
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 64 << 10)
        s.settimeout(60)
        s.connect(("127.0.0.1", timed.port))
        # With the head of a second request pipelined behind it, incomplete until the response has been read.
        request = f"GET /v1/samples?count={count}&seed=4&format=bin HTTP/1.1\r\nHost: x\r\n\r\n"
        s.sendall(request.encode() + b"GET /healthz HTTP/1.1\r\nHo")
        status, headers, rest = _response_head(s)
        assert status == 200
        length = int(headers["content-length"])
        assert length == count * 8
        body = bytearray(rest)
        # Stall twice for longer than the request timeout while the response is being sent.
        pauses = {length // 8, length // 2}
        while len(body) < length:
            chunk = s.recv(min(256 << 10, length - len(body)))
            assert chunk, f"the server closed after {len(body)} of {length} bytes"
            before = len(body)
            body += chunk
            if any(before < p <= len(body) for p in pauses):
                time.sleep(REQUEST_TIMEOUT + 1)
        assert np.array_equal(np.frombuffer(bytes(body), "<f4").reshape(-1, 2), ppj.generate(count, 4))
        # The pipelined request, completed now, is served on the same connection.
        s.sendall(b"st: x\r\n\r\n")
        status, headers, rest = _response_head(s)
        assert status == 200 and json.loads(_read_body(s, headers, rest))["status"] == "ok"


# ---- connection bound ------------------------------------------------------------------------------------------


def test_connections_beyond_the_bound_get_503_problem_json() -> None:
    with live_server("--max-connections", "2", "--keep-alive-timeout", "60", "--max-count", "1000") as server:
        held = []
        try:
            for _ in range(2):
                s = _connect(server.port, timeout=30)
                held.append(s)
                s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
                status, headers, rest = _response_head(s)
                assert status == 200
                _read_body(s, headers, rest)
            with _connect(server.port, timeout=30) as s:
                s.sendall(b"GET /v1/info HTTP/1.1\r\nHost: x\r\n\r\n")
                answer = _read_until_closed(s)
            head, _, body = answer.partition(b"\r\n\r\n")
            assert head.startswith(b"HTTP/1.1 503 "), answer[:300]
            assert b"content-type: application/problem+json" in head.lower()
            assert b"retry-after: 1" in head.lower()
            doc = json.loads(body)
            assert doc["status"] == 503 and doc["type"] == "/docs#problem-overloaded"
            assert "PPJ_MAX_CONNECTIONS" in doc["detail"]
            # The held connections are still served.
            held[0].sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
            assert _response_head(held[0])[0] == 200
        finally:
            for s in held:
                s.close()
        # Once they are gone, new connections are served again (the server notices the close soon after).
        deadline = time.monotonic() + 30
        while server.get("/v1/info")[0] != 200:
            assert time.monotonic() < deadline, "still refusing after the held connections closed"
            time.sleep(0.2)


# ---- settings --------------------------------------------------------------------------------------------------


def test_hardening_defaults() -> None:
    s = Settings()
    assert (s.rate_limit, s.rate_burst, s.max_connections, s.keep_alive_timeout, s.request_timeout) == (
        0,
        0,
        1000,
        5,
        15,
    )
    assert load_settings(["--rate-limit", "20"], {}).burst == 40
    assert load_settings([], {"PPJ_RATE_LIMIT": "20", "PPJ_RATE_BURST": "7"}).burst == 7
    env = {"PPJ_KEEP_ALIVE_TIMEOUT": "9", "PPJ_MAX_CONNECTIONS": "5"}
    s = load_settings(["--max-connections", "64", "--request-timeout", "3"], env)
    assert (s.max_connections, s.request_timeout, s.keep_alive_timeout) == (64, 3, 9)


@pytest.mark.parametrize(
    ("argv", "env", "piece"),
    [
        (["--rate-limit", "-1"], {}, "--rate-limit='-1': not an integer; allowed: 0..1000000"),
        ([], {"PPJ_RATE_LIMIT": "2.5"}, "PPJ_RATE_LIMIT='2.5': not an integer; allowed: 0..1000000"),
        ([], {"PPJ_RATE_BURST": "1000001"}, "PPJ_RATE_BURST='1000001': out of range; allowed: 0..1000000"),
        (["--max-connections", "0"], {}, "--max-connections='0': out of range; allowed: 1..1000000"),
        ([], {"PPJ_MAX_CONNECTIONS": "many"}, "PPJ_MAX_CONNECTIONS='many': not an integer; allowed: 1..1000000"),
        (["--keep-alive-timeout", "0"], {}, "--keep-alive-timeout='0': out of range; allowed: 1..3600"),
        ([], {"PPJ_REQUEST_TIMEOUT": "0"}, "PPJ_REQUEST_TIMEOUT='0': out of range; allowed: 1..3600"),
        (["--request-timeout", "3601"], {}, "--request-timeout='3601': out of range; allowed: 1..3600"),
    ],
)
def test_bad_hardening_settings(argv, env, piece) -> None:
    with pytest.raises(SettingsError) as e:
        load_settings(argv, env)
    assert piece in str(e.value)


def test_settings_object_checks_ranges() -> None:
    for bad in ({"rate_limit": -1}, {"max_connections": 0}, {"request_timeout": 0}, {"keep_alive_timeout": 99999}):
        with pytest.raises(SettingsError, match=next(iter(bad))):
            Settings(**bad)


@pytest.mark.parametrize(
    ("argv", "env", "piece"),
    [
        (["--request-timeout", "0"], {}, "--request-timeout='0': out of range; allowed: 1..3600"),
        ([], {"PPJ_RATE_LIMIT": "fast"}, "PPJ_RATE_LIMIT='fast': not an integer; allowed: 0..1000000"),
        ([], {"PPJ_MAX_CONNECTIONS": "0"}, "PPJ_MAX_CONNECTIONS='0': out of range; allowed: 1..1000000"),
    ],
)
def test_serve_refuses_bad_hardening_settings(argv, env, piece) -> None:
    import os

    proc = subprocess.run(
        [*serve_command(), *argv], env=dict(os.environ, **env), capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and piece in lines[0], proc.stderr
