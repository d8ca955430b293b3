"""Against a real `ppj serve` process on a free loopback port."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import threading

import numpy as np
import pytest

import ppj

from .conftest import TEST_MAX_COUNT, decode, free_port, live_server, serve_command
from .test_errors import BAD_QUERIES


@pytest.mark.parametrize("fmt", ["json", "npy", "bin", "csv"])
@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_live_formats_decode_to_generate(server, fmt, dtype):
    status, headers, body = server.get(f"/v1/samples?count=2000&seed=31&offset=777&dtype={dtype}&format={fmt}")
    assert status == 200
    assert np.array_equal(decode(fmt, dtype, body), ppj.generate(2000, 31, offset=777, dtype=dtype))
    assert headers["etag"] == f'"{ppj.ALGORITHM}-s31-o777-c2000-{dtype}-{fmt}"'


def test_live_readme_example(server):
    status, headers, body = server.get("/v1/samples?count=16&seed=7")
    assert status == 200
    assert headers["content-type"] == "application/json"
    assert np.array_equal(decode("json", "float32", body), ppj.generate(16, 7))


def test_live_conditional_request_and_head(server):
    url = "/v1/samples?count=5000&seed=32"
    status, headers, body = server.get(url, {"Accept": "text/csv"})
    assert status == 200 and headers["vary"] == "Accept"
    status, h304, body304 = server.get(url, {"Accept": "text/csv", "If-None-Match": headers["etag"]})
    assert status == 304 and body304 == b""
    assert (h304["etag"], h304["cache-control"], h304["vary"]) == (headers["etag"], headers["cache-control"], "Accept")
    status, hhead, bhead = server.get(url, {"Accept": "text/csv"}, method="HEAD")
    assert status == 200 and bhead == b""
    assert int(hhead["content-length"]) == len(body)


def test_live_bad_inputs_are_problems_and_the_server_goes_on(server):
    for query, status, parameter, _ in BAD_QUERIES:
        got, headers, body = server.get("/v1/samples?" + query)
        assert got == status, query
        assert headers["content-type"] == "application/problem+json"
        problem = json.loads(body)
        assert problem["status"] == status and problem["parameter"] == parameter
    for method in ("POST", "DELETE"):
        got, headers, body = server.get("/v1/samples?count=1", method=method)
        assert got == 405 and headers["content-type"] == "application/problem+json"
        assert "GET" in headers["allow"]
    got, headers, _ = server.get("/no/such/path")
    assert got == 404 and headers["content-type"] == "application/problem+json"
    got, _, body = server.get("/v1/samples?count=3&seed=1")
    assert got == 200 and len(json.loads(body)["samples"]) == 3


def test_live_32_concurrent_requests_for_a_new_sequence_generate_once(server):
    count, seed = 1 << 21, 987654321
    url = f"/v1/samples?count={count}&seed={seed}&format=bin"
    before = server.info()["cache"]
    barrier = threading.Barrier(32)
    digests: list[str] = []
    errors: list[BaseException] = []

    def fetch() -> None:
        try:
            barrier.wait(30)
            status, _, body = server.get(url)
            assert status == 200
            digests.append(hashlib.sha256(body).hexdigest())
        except BaseException as exc:  # reported below
            errors.append(exc)

    threads = [threading.Thread(target=fetch) for _ in range(32)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not errors, errors
    after = server.info()["cache"]
    assert len(digests) == 32 and len(set(digests)) == 1
    assert digests[0] == hashlib.sha256(ppj.generate(count, seed).astype("<f4").tobytes()).hexdigest()
    assert after["generations"] - before["generations"] == 1
    assert after["misses"] - before["misses"] == 1
    # The others either waited for that job or came after it and found it cached; none generated again.
    assert (after["coalesced"] - before["coalesced"]) + (after["hits"] - before["hits"]) == 31
    assert after["generated_samples"] - before["generated_samples"] == count


def test_live_info_and_metrics(server):
    info = server.info()
    assert info["algorithm"] == ppj.ALGORITHM and info["version"] == ppj.__version__
    assert info["limits"]["max_count"] == TEST_MAX_COUNT
    assert info["backend"]["requested"] == "auto"
    assert info["backend"]["device"]
    status, headers, body = server.get("/metrics")
    assert status == 200 and headers["content-type"].startswith("text/plain; version=0.0.4")
    text = body.decode()
    values = {}
    for line in text.splitlines():
        if line and not line.startswith("#"):
            name, value = line.rsplit(" ", 1)
            values[name] = float(value)
    for name in (
        "ppj_cache_hits_total",
        "ppj_cache_misses_total",
        "ppj_cache_evictions_total",
        "ppj_cache_bytes",
        "ppj_cache_entries",
        "ppj_generations_total",
    ):
        assert name in values, name
    assert values["ppj_cache_bytes"] <= values["ppj_cache_capacity_bytes"]
    assert values['ppj_http_responses_total{code="200"}'] >= 1


def test_settings_from_the_environment():
    with live_server(env={"PPJ_MAX_COUNT": "100", "PPJ_CACHE_BYTES": "1MiB", "PPJ_BACKEND": "cpu"}) as s:
        info = s.info()
        assert info["limits"] == {"max_count": 100, "max_dimensions": 64, "index_space": 2**32, "cache_bytes": 1 << 20}
        assert info["backend"]["name"] == "cpu"
        assert s.get("/v1/samples?count=100")[0] == 200
        status, _, body = s.get("/v1/samples?count=101")
        assert status == 400 and "0..100" in json.loads(body)["detail"]


def test_flags_override_the_environment():
    with live_server("--max-count", "50", env={"PPJ_MAX_COUNT": "100"}) as s:
        assert s.info()["limits"]["max_count"] == 50


@pytest.mark.parametrize(
    ("args", "env", "piece"),
    [
        (["--port", "99999"], {}, "--port"),
        (["--port", "http"], {}, "--port"),
        ([], {"PPJ_PORT": "-1"}, "PPJ_PORT"),
        ([], {"PPJ_CACHE_BYTES": "lots"}, "PPJ_CACHE_BYTES"),
        (["--cache-bytes", "12XB"], {}, "--cache-bytes"),
        (["--max-count", "0"], {}, "--max-count"),
        ([], {"PPJ_MAX_COUNT": str(2**32 + 1)}, "PPJ_MAX_COUNT"),
        (["--backend", "gpu9000"], {}, "gpu9000"),
        ([], {"PPJ_HOST": "  "}, "PPJ_HOST"),
    ],
)
def test_invalid_settings_stop_the_start_with_one_line(args, env, piece):
    import os

    port = [] if "--port" in args or "PPJ_PORT" in env else ["--port", str(free_port())]
    run = subprocess.run(
        [*serve_command(), *port, *args], env=dict(os.environ, **env), capture_output=True, text=True, timeout=30
    )
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    assert piece in lines[0] and "error" in lines[0]


def test_a_port_in_use_fails_the_start():
    with live_server() as s:
        run = subprocess.run([*serve_command(), "--port", str(s.port)], capture_output=True, text=True, timeout=60)
        assert run.returncode != 0
        assert s.get("/healthz")[0] == 200


def test_python_m_ppj_service_runs_the_same_server():
    run = subprocess.run([sys.executable, "-m", "ppj_service", "--help"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0
    for flag in ("--host", "--port", "--backend", "--cache-bytes", "--max-count"):
        assert flag in run.stdout


def test_a_client_that_leaves_mid_body_does_not_hurt_the_server(server):
    import socket

    for fmt in ("json", "bin"):
        with socket.create_connection(("127.0.0.1", server.port), timeout=30) as s:
            s.sendall(
                f"GET /v1/samples?count={TEST_MAX_COUNT}&seed=55&format={fmt} HTTP/1.1\r\nHost: x\r\n\r\n".encode()
            )
            assert s.recv(4096).startswith(b"HTTP/1.1 200")
    status, _, body = server.get("/v1/samples?count=16&seed=7")
    assert status == 200 and np.array_equal(decode("json", "float32", body), ppj.generate(16, 7))
    assert server.get("/healthz")[0] == 200


def test_sigterm_stops_the_server_cleanly():
    with live_server() as s:
        assert s.get("/v1/samples?count=1000&seed=3&format=bin")[0] == 200
        s.process.terminate()
        assert s.process.wait(timeout=30) == 0
