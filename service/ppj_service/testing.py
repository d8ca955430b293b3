"""A live server process on a loopback port, for the tests (tests/service, tests/deploy) and the HTTP benchmark
(bench/http): start it, poll it until /healthz answers 200, stop it. Standard library only.

    with running([*serve_command(), "--port", str(port)], port) as server:
        ...  # server.base, server.pid, server.output()

Its output (stdout and stderr) goes to a file, never to a pipe nobody reads (a full pipe would stall the server).
"""

from __future__ import annotations

import contextlib
import http.client
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

LOOPBACK = "127.0.0.1"


class ServerError(RuntimeError):
    """The server exited, did not answer in time, or ignored SIGTERM; the message ends with its output."""


def free_port(host: str = LOOPBACK) -> int:
    """A TCP port on `host` that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def serve_command() -> list[str]:
    """`ppj serve` of this environment (the command line beside the interpreter, else on PATH), else
    `python -m ppj_service` (the same server)."""
    ppj = Path(sys.executable).with_name("ppj")
    if ppj.exists():
        return [str(ppj), "serve"]
    found = shutil.which("ppj")
    return [found, "serve"] if found else [sys.executable, "-m", "ppj_service"]


def healthy(port: int, host: str = LOOPBACK, timeout: float = 2.0) -> bool:
    """Whether GET /healthz on host:port answers 200 now."""
    conn = http.client.HTTPConnection(host, port, timeout=timeout)
    try:
        conn.request("GET", "/healthz")
        return conn.getresponse().status == 200
    except (OSError, http.client.HTTPException):
        return False
    finally:
        conn.close()


class ServerProcess:
    """One server process. `env` is its whole environment (default: this one's), and may be changed before start."""

    def __init__(
        self, command: Sequence[str], port: int, *, env: Mapping[str, str] | None = None, host: str = LOOPBACK
    ) -> None:
        self.command = list(command)
        self.port = port
        self.host = host
        self.env = dict(os.environ if env is None else env)
        self.log = tempfile.NamedTemporaryFile(prefix="ppj-serve-", suffix=".log", delete=False)  # noqa: SIM115
        self.proc: subprocess.Popen[bytes] | None = None

    @property
    def base(self) -> str:
        return f"http://{self.host}:{self.port}"

    @property
    def pid(self) -> int:
        assert self.proc is not None, "not started"
        return self.proc.pid

    def start(self, wait: bool = True, timeout: float = 60.0) -> ServerProcess:
        self.proc = subprocess.Popen(
            self.command, env=self.env, stdin=subprocess.DEVNULL, stdout=self.log, stderr=subprocess.STDOUT
        )
        if wait:
            self.wait_ready(timeout)
        return self

    def output(self) -> str:
        """Everything the process wrote so far."""
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def wait_ready(self, timeout: float = 60.0, host: str | None = None) -> None:
        """Polls /healthz until it answers 200; ServerError if the process exits first or `timeout` passes."""
        assert self.proc is not None, "not started"
        deadline = time.monotonic() + timeout
        while True:
            if self.proc.poll() is not None:
                raise ServerError(f"the server exited with {self.proc.returncode}:\n{self.output()[-3000:]}")
            if healthy(self.port, host or self.host):
                return
            if time.monotonic() > deadline:
                raise ServerError(f"the server did not answer /healthz within {timeout:g} s:\n{self.output()[-3000:]}")
            time.sleep(0.1)

    def terminate(self, timeout: float = 30.0) -> int:
        """SIGTERM and wait for the exit status; a server still alive after `timeout` seconds is killed and
        ServerError raised."""
        assert self.proc is not None, "not started"
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise ServerError(f"the server ignored SIGTERM for {timeout:g} s") from None
        return self.proc.returncode

    def stop(self, grace: float = 20.0) -> None:
        """Ends the process if it still runs (SIGTERM, then SIGKILL after `grace` seconds; at once for 0) and removes
        its output file. Never raises for the process itself."""
        if self.proc is not None and self.proc.poll() is None:
            if grace > 0:
                self.proc.send_signal(signal.SIGTERM)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    self.proc.wait(timeout=grace)
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.log.name)


@contextlib.contextmanager
def running(
    command: Sequence[str],
    port: int,
    *,
    env: Mapping[str, str] | None = None,
    timeout: float = 60.0,
    grace: float = 20.0,
) -> Iterator[ServerProcess]:
    """A started, healthy server for the `with` block; stopped after it, also when the block fails."""
    server = ServerProcess(command, port, env=env)
    try:
        server.start(timeout=timeout)
        yield server
    finally:
        server.stop(grace)
