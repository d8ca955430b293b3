"""Fixtures: the app through Starlette's test client, and a real `ppj serve` process on a free loopback port."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from starlette.testclient import TestClient

from ppj_service import Settings, create_app

TEST_MAX_COUNT = 1 << 22
TEST_CACHE_BYTES = 256 << 20


@contextlib.contextmanager
def app_client(**settings: object) -> Iterator[TestClient]:
    values: dict[str, object] = {"max_count": TEST_MAX_COUNT, "cache_bytes": TEST_CACHE_BYTES}
    values.update(settings)
    generate = values.pop("generate", None)
    app = create_app(Settings(**values), generate=generate)  # type: ignore[arg-type]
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
    assert response.status_code == status, response.text  # type: ignore[attr-defined]
    assert response.headers["content-type"] == "application/problem+json"  # type: ignore[attr-defined]
    body = response.json()  # type: ignore[attr-defined]
    assert {"type", "title", "status", "detail"} <= body.keys()
    assert body["status"] == status
    assert isinstance(body["detail"], str) and body["detail"]
    return body  # type: ignore[no-any-return]


# ---- a real server -------------------------------------------------------------------------------------------


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve_command() -> list[str]:
    """`ppj serve` of this environment (the command line delegates to ppj_service), else `python -m ppj_service`."""
    ppj = Path(sys.executable).with_name("ppj")
    if ppj.exists():
        return [str(ppj), "serve"]
    found = shutil.which("ppj")
    return [found, "serve"] if found else [sys.executable, "-m", "ppj_service"]


class LiveServer:
    def __init__(self, port: int, process: subprocess.Popen[bytes]) -> None:
        self.port = port
        self.process = process
        self.base = f"http://127.0.0.1:{port}"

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
        return json.loads(body)  # type: ignore[no-any-return]


@contextlib.contextmanager
def live_server(*flags: str, env: dict[str, str] | None = None) -> Iterator[LiveServer]:
    port = free_port()
    run_env = dict(os.environ, **(env or {}))
    cmd = [*serve_command(), "--port", str(port), "--no-access-log", *flags]
    proc = subprocess.Popen(cmd, env=run_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    server = LiveServer(port, proc)
    try:
        deadline = time.monotonic() + 60
        while True:
            if proc.poll() is not None:
                out = proc.stdout.read().decode() if proc.stdout else ""
                raise AssertionError(f"server exited with {proc.returncode}: {out}")
            try:
                if server.get("/healthz")[0] == 200:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise AssertionError("server did not answer /healthz within 60 s")
            time.sleep(0.1)
        yield server
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        if proc.stdout:
            proc.stdout.close()


@pytest.fixture(scope="module")
def server() -> Iterator[LiveServer]:
    with live_server("--max-count", str(TEST_MAX_COUNT), "--cache-bytes", str(TEST_CACHE_BYTES)) as s:
        yield s
