"""Fixtures: the app through Starlette's test client, and a real `ppj serve` process on a free loopback port."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import subprocess
import urllib.error
import urllib.request
from collections.abc import Iterator

import numpy as np
import pytest
from starlette.testclient import TestClient

from ppj_service import Settings, create_app
from ppj_service.testing import ServerProcess, free_port, serve_command

TEST_MAX_COUNT = 1 << 22
TEST_CACHE_BYTES = 256 << 20


@contextlib.contextmanager
def app_client(**settings: object) -> Iterator[TestClient]:
    values: dict[str, object] = {"max_count": TEST_MAX_COUNT, "cache_bytes": TEST_CACHE_BYTES}
    values.update(settings)
    generate = values.pop("generate", None)
    app = create_app(Settings(**values), generate=generate)
    with TestClient(app, base_url="http://127.0.0.1") as client:
        yield client


@pytest.fixture
def client() -> Iterator[TestClient]:
    with app_client() as c:
        yield c


def decode(fmt: str, dtype: str, body: bytes) -> np.ndarray:
    """A response body back to a (count, 2) array of `dtype`, with standard parsers only."""
    if fmt == "npy":
        return np.load(io.BytesIO(body), allow_pickle=False)
    if fmt == "bin":
        return np.frombuffer(body, dtype=np.dtype(dtype).newbyteorder("<")).reshape(-1, 2)
    if fmt == "json":
        rows = json.loads(body)["samples"]
    else:
        reader = csv.reader(io.StringIO(body.decode("utf-8")))
        assert next(reader) == ["x", "y"]
        rows = list(reader)
    if dtype == "uint32":
        return np.array([[int(x), int(y)] for x, y in rows], dtype=np.uint64).astype(np.uint32).reshape(-1, 2)
    # Each number read as a Python float (a double), then rounded to dtype: exact only if the text round-trips.
    return np.array([[float(x), float(y)] for x, y in rows], dtype=np.float64).astype(dtype).reshape(-1, 2)


def assert_problem(response: object, status: int) -> dict[str, object]:
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    body = response.json()
    assert {"type", "title", "status", "detail"} <= body.keys()
    assert body["status"] == status
    assert isinstance(body["detail"], str) and body["detail"]
    return body


# ---- a real server -------------------------------------------------------------------------------------------


class LiveServer(ServerProcess):
    """A `ppj serve` process (ppj_service.testing) with a client: get() and info()."""

    @property
    def process(self) -> subprocess.Popen[bytes]:
        assert self.proc is not None
        return self.proc

    def get(
        self, path: str, headers: dict[str, str] | None = None, method: str = "GET"
    ) -> tuple[int, dict[str, str], bytes]:
        req = urllib.request.Request(self.base + path, headers=headers or {}, method=method)
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                return r.status, {k.lower(): v for k, v in r.headers.items()}, r.read()
        except urllib.error.HTTPError as e:
            return e.code, {k.lower(): v for k, v in e.headers.items()}, e.read()

    def info(self) -> dict[str, object]:
        status, _, body = self.get("/v1/info")
        assert status == 200
        return json.loads(body)


@contextlib.contextmanager
def live_server(*flags: str, env: dict[str, str] | None = None) -> Iterator[LiveServer]:
    port = free_port()
    cmd = [*serve_command(), "--port", str(port), "--no-access-log", *flags]
    server = LiveServer(cmd, port, env=dict(os.environ, **(env or {})))
    try:
        server.start()
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="module")
def server() -> Iterator[LiveServer]:
    with live_server("--max-count", str(TEST_MAX_COUNT), "--cache-bytes", str(TEST_CACHE_BYTES)) as s:
        yield s
