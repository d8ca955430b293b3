"""deploy/nginx.conf run for real: Debian's nginx in front of two `ppj serve` replicas, all on loopback ports.

The config under test is deploy/nginx.conf itself; only its paths (into a temporary prefix) and its addresses (loopback
ports) are rewritten, and every rewrite must match, so a change of the file's shape fails here instead of silently
testing something else.
"""

from __future__ import annotations

import contextlib
import http.client
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest
from deploy_support import LOOPBACK, REPO, Server, assert_problem, assert_same, expected, free_port, get

CONFIG = REPO / "deploy" / "nginx.conf"


def render_config(prefix: Path, port: int, replicas: list[int], rate: str) -> str:
    text = CONFIG.read_text()
    rewrites = [
        (r"^pid /run/nginx-ppj\.pid;$", f"pid {prefix}/nginx.pid;", 1),
        (r"/var/log/nginx/", f"{prefix}/logs/", 2),
        (r"/var/cache/nginx/", f"{prefix}/cache/", 6),
        (r"^(\s*)listen 8080;$", rf"\g<1>listen {LOOPBACK}:{port};", 1),
        (r"^(\s*)server ppj-1:8000 ", rf"\g<1>server {LOOPBACK}:{replicas[0]} ", 1),
        (r"^(\s*)server ppj-2:8000 ", rf"\g<1>server {LOOPBACK}:{replicas[1]} ", 1),
        (r"^worker_processes auto;$", "worker_processes 2;", 1),
        (r" rate=100r/s;", f" rate={rate};", 1),
    ]
    for pattern, repl, count in rewrites:
        text, n = re.subn(pattern, repl, text, flags=re.MULTILINE)
        assert n == count, f"deploy/nginx.conf: expected {count} match(es) of {pattern!r}, found {n}"
    return text


@dataclass
class Tier:
    port: int
    replicas: list[Server]
    prefix: Path

    def access_log(self) -> list[str]:
        return (self.prefix / "logs" / "ppj-access.log").read_text().splitlines()

    def replica_lookups(self) -> int:
        """Sample requests that reached the replicas: answered from their caches, by joining a generation already
        under way, or by generating (hits + coalesced + misses)."""
        total = 0
        for r in self.replicas:
            if r.proc is not None and r.proc.poll() is None:
                cache = r.info()["cache"]
                total += cache["hits"] + cache["coalesced"] + cache["misses"]
        return total


@contextlib.contextmanager
def nginx_in_front(replicas: list[Server], rate: str) -> Iterator[Tier]:
    """deploy/nginx.conf, rewritten to loopback, in front of two running replicas."""
    nginx = shutil.which("nginx") or "/usr/sbin/nginx"
    if not os.path.exists(nginx):
        pytest.fail("nginx is not installed: run scripts/install-deps.sh deploy (make test does)")
    prefix = Path(tempfile.mkdtemp(prefix="ppj-nginx-"))
    for sub in ("logs", "cache"):
        (prefix / sub).mkdir()
    if os.geteuid() == 0:
        # nginx's workers drop to 'nobody' when started as root; they write the cache and temp files.
        import pwd

        os.chmod(prefix, 0o755)
        nobody = pwd.getpwnam("nobody")
        os.chown(prefix / "cache", nobody.pw_uid, nobody.pw_gid)
    port = free_port()
    (prefix / "nginx.conf").write_text(render_config(prefix, port, [r.port for r in replicas], rate))
    cmd = [nginx, "-p", f"{prefix}/", "-c", str(prefix / "nginx.conf"), "-g", "daemon off;"]
    proc = None
    try:
        check = subprocess.run([*cmd, "-t"], capture_output=True, text=True, timeout=30, check=False)
        assert check.returncode == 0, check.stderr
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 30
        while True:
            assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
            with contextlib.suppress(OSError):
                if get(port, "/nginx-healthz", timeout=2)[0] == 200:
                    break
            assert time.monotonic() < deadline, "nginx did not start"
            time.sleep(0.1)
        yield Tier(port, replicas, prefix)
    finally:
        if proc is not None:
            proc.send_signal(signal.SIGQUIT)  # graceful
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            if proc.stderr:
                proc.stderr.close()
        shutil.rmtree(prefix, ignore_errors=True)


@pytest.fixture(scope="module")
def replicas() -> Iterator[list[Server]]:
    servers = [Server(env={"PPJ_CACHE_BYTES": str(64 << 20), "PPJ_ACCESS_LOG": "0"}) for _ in range(2)]
    try:
        for r in servers:
            r.start(wait=False)
        for r in servers:
            r.wait_ready()
        yield servers
    finally:
        for r in servers:
            r.close()


@pytest.fixture(scope="module")
def tier(replicas: list[Server]) -> Iterator[Tier]:
    # The rate limit raised out of the way of the load below; test_request_rate_is_bounded checks it.
    with nginx_in_front(replicas, rate="100000r/s") as t:
        yield t


def test_repeated_requests_are_hits_with_identical_bytes(tier: Tier) -> None:
    path = "/v1/samples?count=4096&seed=424242&format=bin"
    statuses, bodies = [], []
    for _ in range(4):
        status, headers, body = get(tier.port, path)
        assert status == 200, body[:200]
        statuses.append(headers.get("x-cache-status"))
        bodies.append(body)
    assert statuses == ["MISS", "HIT", "HIT", "HIT"], statuses
    assert all(b == bodies[0] for b in bodies)
    assert_same("bin", "float32", bodies[0], expected(4096, seed=424242))
    # A conditional request is answered from the cache with 304.
    etag = get(tier.port, path)[1]["etag"]
    status, headers, body = get(tier.port, path, {"If-None-Match": etag})
    assert status == 304, status
    assert body == b""
    # Errors are never stored: the same bad request reaches a replica again.
    for _ in range(2):
        status, headers, _ = get(tier.port, "/v1/samples?count=-1")
        assert status == 400, status
        assert headers.get("x-cache-status") in ("MISS", "BYPASS", None, ""), headers


def test_burst_of_identical_misses_reaches_the_replicas_once(tier: Tier) -> None:
    # Large enough (8 MiB of float32) that the burst is under way while the first request is still generating.
    path = "/v1/samples?count=1048576&seed=8675309&format=bin"
    before_lookups = tier.replica_lookups()
    before_log = len(tier.access_log())
    barrier = threading.Barrier(32)

    def one(_: int) -> tuple[int, str, bytes]:
        conn = http.client.HTTPConnection(LOOPBACK, tier.port, timeout=60)
        try:
            conn.connect()
            barrier.wait(timeout=30)
            conn.request("GET", path)
            resp = conn.getresponse()
            return resp.status, resp.getheader("X-Cache-Status") or "", resp.read()
        finally:
            conn.close()

    with ThreadPoolExecutor(max_workers=32) as pool:
        results = list(pool.map(one, range(32)))
    assert [s for s, _, _ in results] == [200] * 32
    bodies = {b for _, _, b in results}
    assert len(bodies) == 1, "the burst got different bytes"
    assert_same("bin", "float32", results[0][2], expected(1048576, seed=8675309))
    # The replicas saw one request: their lookup counters moved by one, and nginx logged one upstream address.
    assert tier.replica_lookups() - before_lookups == 1
    time.sleep(0.2)  # nginx writes its access log after the response
    lines = [ln for ln in tier.access_log()[before_log:] if "seed=8675309" in ln]
    assert len(lines) == 32, lines
    upstream = [ln for ln in lines if "upstream=-" not in ln]
    assert len(upstream) == 1, upstream
    assert sum(1 for _, c, _ in results if c == "MISS") == 1, [c for _, c, _ in results]


def test_stalled_clients_are_cut_off_at_the_edge(tier: Tier) -> None:
    # Half a request line, then nothing: nginx closes the connection after client_header_timeout (10 s), with a
    # 408 or without a word; the 30 s socket timeout only bounds the test.
    with socket.create_connection((LOOPBACK, tier.port), timeout=30) as s:
        s.sendall(b"GET /v1/samples?count=1")
        data = b""
        while chunk := s.recv(4096):
            data += chunk
    assert data == b"" or data.startswith(b"HTTP/1.1 408"), data[:200]
    assert get(tier.port, "/v1/samples?count=16&format=bin")[0] == 200


def test_request_rate_is_bounded(replicas: list[Server]) -> None:
    # The shipped burst (200) with a low rate: a quick run of cached requests from one client goes past it.
    with nginx_in_front(replicas, rate="5r/s") as t:
        path = "/v1/samples?count=16&seed=31&format=bin"
        statuses, limited = [], None
        conn = http.client.HTTPConnection(LOOPBACK, t.port, timeout=30)
        try:
            for _ in range(400):
                conn.request("GET", path)
                resp = conn.getresponse()
                body = resp.read()
                statuses.append(resp.status)
                if resp.status == 429 and limited is None:
                    limited = (dict((k.lower(), v) for k, v in resp.getheaders()), body)
        finally:
            conn.close()
        assert set(statuses) == {200, 429}, set(statuses)
        assert statuses[:200] == [200] * 200, "the burst allowance was not honoured"
        assert limited is not None
        assert_problem(429, *limited)
        assert limited[0].get("retry-after") == "1"
        # Tokens come back at the configured rate.
        time.sleep(1.0)
        assert get(t.port, path)[0] == 200


def test_stopping_a_replica_during_load_loses_no_request(tier: Tier) -> None:
    # Distinct seeds, so every request is a cache miss that nginx must send to a replica.
    n_clients, per_client = 4, 60
    seed0 = 10_000_000
    stop_after = threading.Event()
    done = [0]
    lock = threading.Lock()
    failures: list[str] = []

    def client(k: int) -> None:
        conn = http.client.HTTPConnection(LOOPBACK, tier.port, timeout=60)
        try:
            for i in range(per_client):
                seed = seed0 + k * per_client + i
                try:
                    conn.request("GET", f"/v1/samples?count=16384&seed={seed}&format=bin")
                    resp = conn.getresponse()
                    body = resp.read()
                except (OSError, http.client.HTTPException) as exc:
                    failures.append(f"seed {seed}: {exc!r}")
                    conn.close()
                    conn = http.client.HTTPConnection(LOOPBACK, tier.port, timeout=60)
                    continue
                if resp.status != 200:
                    failures.append(f"seed {seed}: {resp.status} {body[:200]!r}")
                else:
                    try:
                        assert_same("bin", "float32", body, expected(16384, seed=seed))
                    except AssertionError as exc:
                        failures.append(f"seed {seed}: {exc}")
                with lock:
                    done[0] += 1
                    if done[0] == n_clients * per_client // 3:
                        stop_after.set()
        finally:
            conn.close()

    threads = [threading.Thread(target=client, args=(k,)) for k in range(n_clients)]
    for t in threads:
        t.start()
    assert stop_after.wait(timeout=120), "the load never got going"
    victim, survivor = tier.replicas
    assert victim.info()["cache"]["misses"] > 0, "the load never reached the replica about to be stopped"
    survivor_before = survivor.info()["cache"]["misses"]
    # A stop as an orchestrator makes it (a rolling update, a scale-down): SIGTERM, the replica
    # finishes what it is sending and refuses new connections; nginx sends those to the survivor.
    # (A SIGKILL in the middle of a body cannot be hidden by any proxy once the head has gone out
    # to the client, so it is not what "loses no request" can promise.)
    victim.proc.send_signal(signal.SIGTERM)
    assert victim.proc.wait(timeout=60) == 0
    for t in threads:
        t.join(timeout=180)
    assert not any(t.is_alive() for t in threads), "a client hung"
    assert failures == [], failures[:10]
    assert done[0] == n_clients * per_client
    assert survivor.info()["cache"]["misses"] > survivor_before, "nothing failed over to the surviving replica"
    # The surviving replica served the rest: it is still healthy and nginx still answers through it.
    assert get(tier.port, "/healthz")[0] == 200
