"""Helpers for the deployment and reliability tests: real `ppj serve` processes on loopback ports.

Every server here listens on 127.0.0.1 only, every client loop is bounded in count and time, and every process a
test starts is stopped by the fixture that started it, also when the test fails.
"""

from __future__ import annotations

import contextlib
import http.client
import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
LOOPBACK = "127.0.0.1"
PROBLEM_JSON = "application/problem+json"
DTYPES = ("float32", "float64", "uint32")
FORMATS = ("json", "npy", "bin", "csv")


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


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


class Server:
    """A `ppj serve` process on a loopback port, its output in a log file."""

    def __init__(
        self,
        env: dict[str, str | None] | None = None,
        args: list[str] | None = None,
        port: int | None = None,
        command: list[str] | None = None,
    ):
        self.port = port or free_port()
        self.args = args if args is not None else ["--port", str(self.port)]
        self.command = command
        self.env = dict(os.environ)
        self.env.setdefault("XDG_RUNTIME_DIR", "/tmp")
        for name, value in (env or {}).items():  # None: leave the variable out
            if value is None:
                self.env.pop(name, None)
            else:
                self.env[name] = value
        self.log = tempfile.NamedTemporaryFile(prefix="ppj-serve-", suffix=".log", delete=False)  # noqa: SIM115
        self.proc: subprocess.Popen[bytes] | None = None

    @property
    def pid(self) -> int:
        assert self.proc is not None
        return self.proc.pid

    def start(self, wait: bool = True) -> Server:
        self.proc = subprocess.Popen(
            self.command or [*ppj_command(), "serve", *self.args],
            env=self.env,
            stdin=subprocess.DEVNULL,
            stdout=self.log,
            stderr=subprocess.STDOUT,
        )
        if wait:
            self.wait_ready()
        return self

    def output(self) -> str:
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def wait_ready(self, timeout: float = 60.0, host: str = LOOPBACK) -> None:
        assert self.proc is not None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"ppj serve exited with {self.proc.returncode}:\n{self.output()[-3000:]}")
            try:
                status, _, _ = get(self.port, "/healthz", timeout=2, host=host)
                if status == 200:
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise AssertionError(f"ppj serve not healthy after {timeout} s:\n{self.output()[-3000:]}")

    def info(self) -> dict:
        status, _, body = get(self.port, "/v1/info")
        assert status == 200, body
        return json.loads(body)

    def terminate(self, timeout: float = 30.0) -> int:
        """SIGTERM and wait; a server still alive after `timeout` seconds is killed and the test fails."""
        assert self.proc is not None
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise AssertionError(f"ppj serve ignored SIGTERM for {timeout} s") from None
        return self.proc.returncode

    def close(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.log.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.log.name)


@contextlib.contextmanager
def running(env: dict[str, str | None] | None = None, args: list[str] | None = None) -> Iterator[Server]:
    server = Server(env=env, args=args)
    try:
        server.start()
        yield server
    finally:
        server.close()
