"""Faults against real server processes: no Vulkan driver, generations that fail, SIGTERM in the middle of load."""

from __future__ import annotations

import http.client
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from deploy_support import LOOPBACK, Server, assert_problem, assert_same, expected, get, ppj_command, running

NO_VULKAN = {"VK_ICD_FILENAMES": "/nonexistent/icd.json", "VK_DRIVER_FILES": "/nonexistent/icd.json"}


def test_no_vulkan_driver_serves_on_cpu() -> None:
    with running(env=NO_VULKAN) as server:
        info = server.info()
        backends = {b["name"]: b for b in info["backends"]}
        assert backends["vulkan"]["available"] is False, backends["vulkan"]
        assert backends["vulkan"].get("reason"), "the unavailable vulkan backend gives no reason"
        assert backends["cpu"]["available"] is True
        # What auto picked: the CPU backend, named in /v1/info.
        assert backends["auto"]["device"].startswith("cpu"), backends["auto"]
        chosen = info["backend"].get("device") or backends["auto"]["device"]
        assert chosen.startswith("cpu"), info["backend"]
        status, _, body = get(server.port, "/v1/samples?count=4096&seed=3&format=npy&dtype=uint32")
        assert status == 200, body[:200]
        assert_same("npy", "uint32", body, expected(4096, seed=3, dtype="uint32"))


def test_vulkan_asked_for_without_a_driver_refuses_to_start() -> None:
    server = Server(env={**NO_VULKAN, "PPJ_BACKEND": "vulkan"})
    try:
        server.start(wait=False)
        assert server.proc is not None
        code = server.proc.wait(timeout=60)
        out = server.output()
        assert code == 2, (code, out)
        assert "vulkan" in out, out
        assert "Traceback" not in out, out
    finally:
        server.close()


def fault_server() -> Server:
    script = Path(__file__).with_name("fault_server.py")
    server = Server()
    server.command = [sys.executable, str(script), str(server.port)]
    return server


def test_failed_generation_is_503_and_not_cached() -> None:
    server = fault_server()
    try:
        server.start()
        path = "/v1/samples?count=1024&seed=666&format=bin"
        for _ in range(2):  # seed 666 fails twice
            status, headers, body = get(server.port, path)
            doc = assert_problem(status, headers, body, 503, 503)
            assert "injected fault" in doc["detail"], doc
            assert "cache-control" not in headers or "immutable" not in headers["cache-control"], headers
            assert "etag" not in headers, headers
            # Other seeds are unaffected while one fails.
            ok = get(server.port, "/v1/samples?count=64&seed=1&format=bin")
            assert ok[0] == 200
        before = server.info()["cache"]
        assert before["generation_failures"] == 2, before
        # Nothing was poisoned: the next request generates afresh, correctly, and is then a cache hit.
        for _ in range(2):
            status, headers, body = get(server.port, path)
            assert status == 200, body[:200]
            assert_same("bin", "float32", body, expected(1024, seed=666))
        after = server.info()["cache"]
        assert after["generations"] == before["generations"] + 1, (before, after)
        assert after["hits"] == before["hits"] + 1, (before, after)

        # Out of memory while generating: also 503, and the server goes on.
        status, headers, body = get(server.port, "/v1/samples?count=10&seed=669")
        assert_problem(status, headers, body, 503, 503)
        assert get(server.port, "/healthz")[0] == 200
    finally:
        server.close()


def test_a_bug_is_a_500_logged_with_its_traceback_not_a_retryable_503() -> None:
    server = fault_server()
    try:
        server.start()
        # Made in one piece, and streamed window by window (its first window fails before the head goes out).
        for path in ("/v1/samples?count=10&seed=670", "/v1/samples?count=300000&seed=670&format=bin"):
            status, headers, body = get(server.port, path)
            doc = assert_problem(status, headers, body, 500, 500)
            assert doc["detail"] == "internal error: TypeError", doc
            assert "retry-after" not in headers, headers
        # Logged once the answer has gone out: wait for the two tracebacks (a bounded wait).
        deadline = time.monotonic() + 10
        while (out := server.output()).count("TypeError: injected bug") < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert out.count("Traceback") >= 2 and out.count("TypeError: injected bug") >= 2, out[-3000:]
        assert get(server.port, "/v1/samples?count=10&seed=1")[0] == 200
    finally:
        server.close()


def test_concurrent_waiters_on_a_failing_generation_all_get_503_then_recover() -> None:
    server = fault_server()
    try:
        server.start()
        path = "/v1/samples?count=4096&seed=668&format=npy"

        def one(_: int) -> tuple[int, dict[str, str], bytes]:
            return get(server.port, path)

        with ThreadPoolExecutor(max_workers=8) as pool:
            results = list(pool.map(one, range(8)))
        statuses = sorted(r[0] for r in results)
        # The failing job is shared by the requests that arrived while it ran; one arriving after it failed
        # starts a new (working) job. None gets a half-made or wrong answer.
        assert statuses[0] == 503, statuses
        assert set(statuses) <= {200, 503}, statuses
        for status, headers, body in results:
            if status == 503:
                assert_problem(status, headers, body, 503, 503)
            else:
                assert_same("npy", "float32", body, expected(4096, seed=668))
        assert server.info()["cache"]["generation_failures"] == 1
        status, _, body = get(server.port, path)
        assert status == 200
        assert_same("npy", "float32", body, expected(4096, seed=668))
    finally:
        server.close()


def test_sigterm_during_load_finishes_in_flight_requests_then_exits_0() -> None:
    # No cache, so every request generates and streams a large body: requests are surely in flight at SIGTERM.
    big = "/v1/samples?count=4194304&seed=77&dtype=float64&format=bin"  # 64 MiB
    want_big = expected(4194304, seed=77, dtype="float64").tobytes()
    with running(env={"PPJ_CACHE_BYTES": "0", "PPJ_ACCESS_LOG": "0"}) as server:
        # One response is certainly in flight: its head and first MiB are read before SIGTERM is sent.
        slow = http.client.HTTPConnection(LOOPBACK, server.port, timeout=60)
        slow.request("GET", big)
        slow_resp = slow.getresponse()
        assert slow_resp.status == 200
        first = slow_resp.read(1 << 20)

        started, stopped = threading.Event(), threading.Event()
        outcomes: list[tuple[str, object]] = []
        lock = threading.Lock()

        def load(k: int) -> None:
            i = 0
            while not stopped.is_set() and i < 200:
                seed = 1000 * k + i
                i += 1
                conn = http.client.HTTPConnection(LOOPBACK, server.port, timeout=60)
                try:
                    conn.request("GET", f"/v1/samples?count=262144&seed={seed}&format=bin")
                    resp = conn.getresponse()
                except (ConnectionRefusedError, ConnectionResetError, http.client.RemoteDisconnected) as exc:
                    # Not accepted or not read before the server stopped listening: never began, so not in flight.
                    with lock:
                        outcomes.append(("not started", repr(exc)))
                    conn.close()
                    if stopped.is_set() or server.proc.poll() is not None:
                        return
                    continue
                # Its response began: it must finish, complete and correct.
                try:
                    body = resp.read()
                    ok = resp.status == 200 and np.array_equal(
                        np.frombuffer(body, dtype="<f4").reshape(-1, 2), expected(262144, seed=seed)
                    )
                    with lock:
                        outcomes.append(("finished" if ok else "wrong", f"{resp.status} {len(body)}"))
                except (OSError, http.client.HTTPException) as exc:
                    with lock:
                        outcomes.append(("cut", repr(exc)))
                finally:
                    conn.close()
                started.set()

        threads = [threading.Thread(target=load, args=(k,)) for k in range(4)]
        for t in threads:
            t.start()
        assert started.wait(timeout=60)
        time.sleep(0.3)
        assert server.proc is not None
        server.proc.send_signal(15)
        # The response begun before SIGTERM is read to its end after it.
        rest = slow_resp.read()
        slow.close()
        assert first + rest == want_big, f"the in-flight response was cut: {len(first) + len(rest)} bytes"
        code = server.proc.wait(timeout=60)
        stopped.set()
        for t in threads:
            t.join(timeout=60)
        assert not any(t.is_alive() for t in threads)
        assert code == 0, (code, server.output()[-2000:])
        kinds = [k for k, _ in outcomes]
        assert "cut" not in kinds and "wrong" not in kinds, [o for o in outcomes if o[0] in ("cut", "wrong")][:10]
        assert kinds.count("finished") > 0


def test_bad_settings_exit_2_with_the_setting_named() -> None:
    for env, name in (({"PPJ_PORT": "70000"}, "PPJ_PORT"), ({"PPJ_CACHE_BYTES": "lots"}, "PPJ_CACHE_BYTES"),
                      ({"PPJ_MAX_COUNT": "0"}, "PPJ_MAX_COUNT"), ({"PPJ_BACKEND": "quantum"}, "quantum")):  # fmt: skip
        proc = subprocess.run(
            [*ppj_command(), "serve"], env={**os.environ, **env}, capture_output=True, text=True,
            timeout=60, check=False,
        )  # fmt: skip
        assert proc.returncode == 2, (env, proc.returncode, proc.stderr)
        assert name in proc.stderr, (env, proc.stderr)
        assert "Traceback" not in proc.stderr
