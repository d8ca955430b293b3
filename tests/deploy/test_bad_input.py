"""Malformed requests over raw sockets against a real `ppj serve` process.

Well-formed HTTP with bad parameters must get a 4xx application/problem+json answer. Broken HTTP (bad request lines,
bad headers, oversized heads) may instead be refused by the HTTP layer with a 4xx or by closing the connection; either
way never a 5xx and never a hang: every socket here has a timeout, and the server must serve normally afterwards.
"""

from __future__ import annotations

import contextlib
import json
import socket
import time

import pytest
from deploy_support import LOOPBACK, PROBLEM_JSON, Server, assert_same, expected, get

TIMEOUT = 15.0

#: Well-formed requests with bad input: (query string or path, expected status).
BAD_QUERIES = [
    ("/v1/samples?count=", 400),
    ("/v1/samples?count=abc", 400),
    ("/v1/samples?count=1.5", 400),
    ("/v1/samples?count=1e3", 400),
    ("/v1/samples?count=0x10", 400),
    ("/v1/samples?count=%EF%BC%91%EF%BC%90", 400),  # fullwidth digits: Python's int() would take them
    ("/v1/samples?count=%D9%A1", 400),  # an Arabic-Indic digit
    ("/v1/samples?count=+5", 400),
    ("/v1/samples?count=%2B5", 400),
    ("/v1/samples?count=-5", 400),
    ("/v1/samples?count=5%00", 400),
    ("/v1/samples?count=%ZZ", 400),
    ("/v1/samples?count=" + "9" * 5000, 400),
    ("/v1/samples?count=99999999999999999999999999999999", 400),
    ("/v1/samples?count=16777217", 400),
    ("/v1/samples?count=4294967297", 400),
    ("/v1/samples?count=10&count=20", 400),
    ("/v1/samples?count=10&seed=1&seed=2", 400),
    ("/v1/samples?count=10&seed=-1", 400),
    ("/v1/samples?count=10&seed=18446744073709551616", 400),
    ("/v1/samples?count=10&seed=" + "1" * 400, 400),
    ("/v1/samples?count=10&offset=-1", 400),
    ("/v1/samples?count=2&offset=4294967295", 400),
    ("/v1/samples?count=10&offset=4294967296", 400),
    ("/v1/samples?count=10&dtype=float16", 400),
    ("/v1/samples?count=10&dtype=", 400),
    ("/v1/samples?count=10&format=xml", 400),
    ("/v1/samples?count=10&format=../../etc/passwd", 400),
    ("/v1/samples?count=10&dtype=uint32&dtype=float64", 400),
    ("/v1/samples", 400),
    ("/v1/samples?", 400),
    ("/v1/samples?&&&", 400),
    ("/v1/samples?=&=", 400),
    ("/v1/samples?count", 400),
    ("/v1/samples?count==10", 400),
    ("/v1/samples/", 404),
    ("/v1/samples/../../etc/passwd", 404),
    ("/v1/", 404),
    ("/" + "a" * 2000, 404),
]


def raw(port: int, data: bytes | list[bytes], *, delay: float = 0.0, timeout: float = TIMEOUT) -> bytes:
    """Send bytes (a list: one piece at a time, `delay` seconds apart) and read until the server closes or the
    response is complete; a timeout here is a hang and fails the test."""
    pieces = data if isinstance(data, list) else [data]
    with socket.create_connection((LOOPBACK, port), timeout=timeout) as s:
        try:
            for piece in pieces:
                s.sendall(piece)
                if delay:
                    time.sleep(delay)
            s.shutdown(socket.SHUT_WR)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the server refused and closed before everything was sent: a clean refusal
        chunks = []
        deadline = time.monotonic() + timeout
        while True:
            try:
                chunk = s.recv(65536)
            except ConnectionResetError:
                break
            except TimeoutError:
                pytest.fail(f"no answer and no close within {timeout} s for {bytes(pieces[0])[:80]!r}")
            if not chunk:
                break
            chunks.append(chunk)
            if time.monotonic() > deadline:
                pytest.fail("the server kept the connection open without finishing")
        return b"".join(chunks)


def parse(resp: bytes) -> tuple[int, dict[str, str], bytes]:
    head, _, body = resp.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    headers = {}
    for ln in lines[1:]:
        k, _, v = ln.partition(":")
        headers[k.strip().lower()] = v.strip()
    return status, headers, body


def assert_refused(resp: bytes, what: str) -> None:
    """A clean refusal at the HTTP layer: nothing (closed), or a 4xx."""
    if resp == b"":
        return
    status, headers, body = parse(resp)
    assert 400 <= status < 500, f"{what}: {status} {body[:200]!r}"
    if headers.get("content-type", "").startswith(PROBLEM_JSON):
        assert json.loads(body)["status"] == status


def served_normally(server: Server) -> None:
    status, _, body = get(server.port, "/v1/samples?count=256&seed=99&format=bin", timeout=TIMEOUT)
    assert status == 200, body[:200]
    assert_same("bin", "float32", body, expected(256, seed=99))


@pytest.mark.parametrize(("target", "status"), BAD_QUERIES, ids=[q[:60] for q, _ in BAD_QUERIES])
def test_bad_parameters_get_problem_json(server: Server, target: str, status: int) -> None:
    resp = raw(server.port, f"GET {target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
    got, headers, body = parse(resp)
    assert got == status, (target, got, body[:300])
    assert headers.get("content-type", "").startswith(PROBLEM_JSON), headers
    doc = json.loads(body)
    assert doc["status"] == got
    assert doc["title"]
    assert doc["detail"]
    assert b"Traceback" not in body


BROKEN_HTTP = [
    ("garbage", b"\x00\x01\x02\x03garbage\r\n\r\n"),
    ("no version", b"GET /healthz\r\n\r\n"),
    ("bad version", b"GET /healthz HTTP/9.9\r\nHost: x\r\n\r\n"),
    ("lower-case method", b"get /healthz HTTP/1.1\r\nHost: x\r\n\r\n"),
    ("unknown method", b"FROB /v1/samples?count=1 HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"),
    ("POST", b"POST /v1/samples?count=1 HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"),
    ("header without colon", b"GET /healthz HTTP/1.1\r\nHost: x\r\nthis is not a header\r\n\r\n"),
    ("space before colon", b"GET /healthz HTTP/1.1\r\nHost : x\r\n\r\n"),
    ("NUL in header", b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-A: a\x00b\r\n\r\n"),
    ("bare LF", b"GET /healthz HTTP/1.1\nHost: x\n\n"),
    ("negative length", b"GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: -1\r\n\r\n"),
    ("two lengths", b"GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\nab"),
    ("bad chunk", b"GET /healthz HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n"),
    ("huge header", b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 200_000 + b"\r\n\r\n"),
    ("many headers", b"GET /healthz HTTP/1.1\r\nHost: x\r\n" + b"X-A: b\r\n" * 20_000 + b"\r\n"),
    ("very long URL", b"GET /v1/samples?count=1&pad=" + b"x" * 300_000 + b" HTTP/1.1\r\nHost: x\r\n\r\n"),
    ("absolute form", b"GET http://example.invalid/etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"),
    ("only CRLFs", b"\r\n" * 1000),
]


@pytest.mark.parametrize(("what", "data"), BROKEN_HTTP, ids=[w for w, _ in BROKEN_HTTP])
def test_broken_http_is_refused_cleanly(server: Server, what: str, data: bytes) -> None:
    resp = raw(server.port, data)
    if resp:
        status, _, body = parse(resp)
        assert status < 500, f"{what}: {status} {body[:200]!r}"
        if status == 200:
            # Lenient parsing of a request the server could still read (e.g. bare LF line ends) is allowed,
            # but only for the health check it asked for, never for something else.
            assert b'"ok"' in body, (what, body[:200])
            return
    assert_refused(resp, what)
    served_normally(server)


def test_slow_client_byte_by_byte_is_served(server: Server) -> None:
    request = b"GET /v1/samples?count=64&seed=5&format=bin HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
    resp = raw(server.port, [request[i : i + 1] for i in range(len(request))], delay=0.01)
    status, _, body = parse(resp)
    assert status == 200
    assert_same("bin", "float32", body, expected(64, seed=5))


def test_stalled_clients_do_not_block_others(server: Server) -> None:
    # 50 connections that send half a request line and stop, and 50 that connect and send nothing.
    stalled = []
    try:
        for i in range(100):
            s = socket.create_connection((LOOPBACK, server.port), timeout=TIMEOUT)
            if i % 2 == 0:
                s.sendall(b"GET /v1/samples?count=1")
            stalled.append(s)
        for _ in range(5):
            served_normally(server)
        # The service closes such connections after PPJ_REQUEST_TIMEOUT (tests/service/test_hardening.py);
        # deploy/nginx.conf (client_header_timeout) closes them at the edge, which test_cache_tier.py checks.
    finally:
        for s in stalled:
            with contextlib.suppress(OSError):
                s.close()
    served_normally(server)


def test_server_survived_the_corpus(server: Server) -> None:
    assert server.proc is not None
    assert server.proc.poll() is None
    served_normally(server)
    counts = server.info()["cache"]
    assert counts["generation_failures"] == 0
    metrics = get(server.port, "/metrics")[2].decode()
    five = [ln for ln in metrics.splitlines() if ln.startswith('ppj_http_responses_total{code="5')]
    assert five == [], five
