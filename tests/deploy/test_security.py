"""Security basics of a real `ppj serve` process: where it listens, that request input never reaches the file system or
a shell, and that response size is bounded by PPJ_MAX_COUNT. (The request rate at the cache tier: test_cache_tier.py;
the service's own rate, connection and request-time bounds: tests/service/test_hardening.py; the container user's
rights: test_container.py.)"""

from __future__ import annotations

import json
import os
import uuid
from pathlib import Path

import pytest
from deploy_support import Server, assert_problem, assert_same, expected, get, running


def _listeners(port: int) -> set[str]:
    """Local addresses listening on `port` (IPv4 and IPv6), from /proc/net/tcp{,6}."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for row in Path(table).read_text().splitlines()[1:]:
            cols = row.split()
            addr, hexport = cols[1].rsplit(":", 1)
            if int(hexport, 16) == port and cols[3] == "0A":
                found.add(addr)
    return found


def test_binds_loopback_unless_told_otherwise() -> None:
    server = Server()
    server.env.pop("PPJ_HOST", None)  # the default, whatever the calling environment says
    try:
        server.start()
        assert _listeners(server.port) == {"0100007F"}, _listeners(server.port)  # 127.0.0.1 only
    finally:
        server.close()


def test_binds_where_told() -> None:
    server = Server(env={"PPJ_HOST": "127.0.0.2"})
    try:
        server.start(wait=False)
        server.wait_ready(host="127.0.0.2")
        assert _listeners(server.port) == {"0200007F"}, _listeners(server.port)
    finally:
        server.close()


TRAVERSAL = [
    "/../../../../etc/passwd",
    "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
    "/v1/samples/../../../etc/passwd",
    "/v1/samples/..%2f..%2f..%2fetc%2fpasswd",
    "/docs/../../../../etc/passwd",
    "/docs/..%2f..%2f..%2fetc%2fpasswd",
    "/openapi.json/../../etc/passwd",
    "//etc/passwd",
    "/etc/passwd",
    "/proc/self/environ",
    "/static/../../etc/passwd",
    "/..\\..\\..\\etc\\passwd",
    "/v1/samples%00.json",
    "/healthz/../../etc/shadow",
]


@pytest.mark.parametrize("path", TRAVERSAL)
def test_paths_never_reach_the_file_system(server: Server, path: str) -> None:
    status, headers, body = get(server.port, path)
    assert status in (400, 404), (path, status)
    assert_problem(status, headers, body)
    assert b"root:" not in body
    assert b"PATH=" not in body


def test_request_input_never_runs_anything(server: Server, tmp_path: Path) -> None:
    canary = tmp_path / f"canary-{uuid.uuid4().hex}"
    for query in (
        f"count=1&format=json;touch%20{canary}",
        f"count=$(touch%20{canary})",
        f"count=1&dtype=`touch%20{canary}`",
        f"count=1&seed=1|touch%20{canary}",
        f"count=1&format=../../../../..{canary}",
    ):
        status, headers, body = get(server.port, f"/v1/samples?{query}")
        assert_problem(status, headers, body)
    assert not canary.exists()


def test_the_endpoints_are_exactly_the_documented_read_only_ones(server: Server) -> None:
    status, _, body = get(server.port, "/openapi.json")
    assert status == 200
    paths = json.loads(body)["paths"]
    documented = {"/v1/samples", "/v1/frames", "/healthz", "/v1/info", "/metrics", "/openapi.json", "/docs"}
    documented |= {"/", "/explorer.js", "/explorer.css"}  # the explorer page and its two files
    assert set(paths) == documented, set(paths)
    for path, ops in paths.items():
        methods = {m for m in ops if m in ("get", "head", "post", "put", "patch", "delete", "options", "trace")}
        assert methods <= {"get", "head"}, (path, methods)
    for method in ("POST", "PUT", "DELETE", "PATCH"):
        for target in ("/v1/samples?count=1", "/v1/frames?spp=1&width=1&height=1"):
            status, headers, body = get(server.port, target, method=method)
            assert status == 405, (target, method, status)
            assert_problem(status, headers, body)


def test_response_size_is_bounded_by_max_count() -> None:
    with running(env={"PPJ_MAX_COUNT": "1000"}) as server:
        assert server.info()["limits"]["max_count"] == 1000
        status, headers, body = get(server.port, "/v1/samples?count=1000&seed=2&dtype=float64&format=bin")
        assert status == 200
        assert len(body) == 1000 * 2 * 8
        assert_same("bin", "float64", body, expected(1000, seed=2, dtype="float64"))
        for query in ("count=1001", "count=1001&format=bin", "count=16777216", "count=1000000000000"):
            status, headers, body = get(server.port, f"/v1/samples?{query}")
            doc = assert_problem(status, headers, body)
            assert "count" in doc["detail"], doc
            assert "1000" in doc["detail"], doc  # the allowed range is named
        status, headers, _ = get(server.port, "/v1/samples?count=1001", method="HEAD")
        assert status == 400
        # Without format=, content negotiation cannot widen it either.
        status, headers, body = get(server.port, "/v1/samples?count=5000", {"Accept": "application/octet-stream"})
        assert_problem(status, headers, body)
