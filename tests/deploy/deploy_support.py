"""Helpers for the deployment and reliability tests: real `ppj serve` processes on loopback ports.

Every server here listens on 127.0.0.1 only, every client loop is bounded in count and time, and every process a
test starts is stopped by the fixture that started it, also when the test fails.
"""

from __future__ import annotations

import contextlib
import http.client
import io
import json
import shutil
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import ppj
from ppj_service.testing import LOOPBACK, ServerProcess, free_port

REPO = Path(__file__).resolve().parents[2]
PROBLEM_JSON = "application/problem+json"
DTYPES = ppj.DTYPES
FORMATS = ("json", "npy", "bin", "csv")


def ppj_command() -> list[str]:
    """The `ppj` command of the environment running the tests (the project's .venv under make)."""
    exe = Path(sys.executable).parent / "ppj"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("ppj")
    if found is None:
        pytest.fail("the ppj command is not installed next to the test interpreter (run through make)")
    return [found]


def get(
    port: int,
    path: str,
    headers: dict[str, str] | None = None,
    *,
    method: str = "GET",
    timeout: float = 30.0,
    host: str = LOOPBACK,
) -> tuple[int, dict[str, str], bytes]:
    """One request on a fresh connection: (status, lower-cased headers, body)."""
    conn = http.client.HTTPConnection(host, port, timeout=timeout)
    try:
        conn.request(method, path, headers=headers or {})
        resp = conn.getresponse()
        body = resp.read()
        return resp.status, {k.lower(): v for k, v in resp.getheaders()}, body
    finally:
        conn.close()


def rss_kib(pid: int) -> int:
    """Resident memory of a process (VmRSS from /proc/PID/status) in KiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError(f"no VmRSS for pid {pid}")


def expected(count: int, seed: int = 0, offset: int = 0, dtype: str = "float32") -> np.ndarray:
    """What the service must return, computed here by the Python package."""
    import ppj

    return ppj.generate(count, seed, offset=offset, dtype=dtype)


def decode(fmt: str, dtype: str, body: bytes) -> np.ndarray:
    """A /v1/samples body back to an array of shape (count, 2) and the given dtype."""
    dt = np.dtype(dtype)
    if fmt == "bin":
        return np.frombuffer(body, dtype=dt.newbyteorder("<")).reshape(-1, 2).astype(dt)
    if fmt == "npy":
        return np.load(io.BytesIO(body), allow_pickle=False)
    if fmt == "json":
        doc = json.loads(body)
        rows = doc["samples"]
        return np.array(rows, dtype=np.float64 if dt.kind == "f" else np.int64).reshape(-1, 2).astype(dt)
    if fmt == "csv":
        text = body.decode("ascii")
        lines = [ln for ln in text.splitlines() if ln and not ln[0].isalpha() and not ln.startswith("#")]
        parse = float if dt.kind == "f" else int
        rows = [[parse(v) for v in ln.split(",")] for ln in lines]
        return np.array(rows, dtype=np.float64 if dt.kind == "f" else np.int64).reshape(-1, 2).astype(dt)
    raise AssertionError(f"unknown format {fmt}")


def assert_same(fmt: str, dtype: str, body: bytes, want: np.ndarray) -> None:
    got = decode(fmt, dtype, body)
    assert got.dtype == want.dtype, (fmt, got.dtype, want.dtype)
    assert got.shape == want.shape, (fmt, got.shape, want.shape)
    assert np.array_equal(got, want), f"{fmt}/{dtype}: response differs from ppj.generate"


def assert_problem(status: int, headers: dict[str, str], body: bytes, lo: int = 400, hi: int = 499) -> dict:
    """An RFC 9457 problem document with a status in [lo, hi]."""
    assert lo <= status <= hi, (status, body[:300])
    assert headers.get("content-type", "").startswith(PROBLEM_JSON), headers
    doc = json.loads(body)
    for key in ("type", "title", "status", "detail"):
        assert key in doc, (key, doc)
    assert doc["status"] == status, doc
    return doc


class Server(ServerProcess):
    """A `ppj serve` process on a loopback port (ppj_service.testing), its output in a log file.

    `env` adds to (or, with None, removes from) this environment; `args` default to `--port PORT`."""

    def __init__(
        self,
        env: dict[str, str | None] | None = None,
        args: list[str] | None = None,
        port: int | None = None,
        command: list[str] | None = None,
    ):
        port = port or free_port()
        args = args if args is not None else ["--port", str(port)]
        super().__init__(command or [*ppj_command(), "serve", *args], port)
        self.args = args
        self.env.setdefault("XDG_RUNTIME_DIR", "/tmp")
        for name, value in (env or {}).items():  # None: leave the variable out
            if value is None:
                self.env.pop(name, None)
            else:
                self.env[name] = value

    def info(self) -> dict:
        status, _, body = get(self.port, "/v1/info")
        assert status == 200, body
        return json.loads(body)

    def close(self) -> None:
        """Kills the process if it still runs (the tests that stop it gracefully call terminate() first)."""
        self.stop(grace=0)


@contextlib.contextmanager
def running(env: dict[str, str | None] | None = None, args: list[str] | None = None) -> Iterator[Server]:
    server = Server(env=env, args=args)
    try:
        server.start()
        yield server
    finally:
        server.close()
