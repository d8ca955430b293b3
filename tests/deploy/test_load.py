"""A bounded mixed load against a real `ppj serve` process: several client processes for PPJ_LOAD_SECONDS (default 60).

Checks: no 5xx, no dropped connection, every success identical to ppj.generate, every bad request a 4xx problem, and
the server's peak resident memory (VmHWM) within its memory before the load plus the cache bound plus a stated margin.
The figures (requests, errors, latency percentiles, memory) are printed and written to build-deploy/load-report.json;
latency is reported, never asserted.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import queue
import re
import threading
import time
from pathlib import Path

import load_client
import pytest
from deploy_support import REPO, get, rss_kib, running

SECONDS = float(os.environ.get("PPJ_LOAD_SECONDS", "60"))
CLIENTS = 3
CACHE_BYTES = 64 << 20
#: Room above "memory before the load + cache bound" for what is not the cache: responses being encoded and sent
#: (a 524288-sample float64 npy is 8 MiB, its JSON far more), allocator slack and uvicorn's buffers.
MARGIN_BYTES = 96 << 20
#: The allocator setting the image runs with (Dockerfile ENV); without it glibc keeps freed response buffers and the
#: peak was about 110 MiB higher in the same load (docs/DEPLOY.md). PPJ_LOAD_ENV='{"NAME": "value" or null}' sets or
#: leaves out variables.
IMAGE_ENV = {
    "MALLOC_MMAP_THRESHOLD_": re.search(r"MALLOC_MMAP_THRESHOLD_=(\d+)", (REPO / "Dockerfile").read_text()).group(1)
}


def _status_kib(pid: int, key: str) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise AssertionError(f"no {key} for pid {pid}")


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else float("nan")


@pytest.mark.slow
def test_mixed_load(capsys: pytest.CaptureFixture[str]) -> None:
    env: dict[str, str | None] = {"PPJ_CACHE_BYTES": str(CACHE_BYTES), "PPJ_ACCESS_LOG": "0", **IMAGE_ENV}
    for name, value in json.loads(os.environ.get("PPJ_LOAD_ENV", "{}")).items():
        # null leaves the variable out (e.g. glibc's default allocator behaviour)
        env[name] = None if value is None else str(value)
    with running(env=env) as server:
        # Warm up every path once (imports, encoders, the generator's threads) before taking the baseline.
        for fmt in ("json", "npy", "bin", "csv"):
            assert get(server.port, f"/v1/samples?count=1000&seed=1&format={fmt}")[0] == 200
        baseline_kib = rss_kib(server.pid)
        peak_sampled = [baseline_kib]
        stop = threading.Event()

        def sample_rss() -> None:
            while not stop.wait(0.1):
                peak_sampled.append(rss_kib(server.pid))

        sampler = threading.Thread(target=sample_rss, daemon=True)
        sampler.start()
        ctx = multiprocessing.get_context("spawn")
        results: multiprocessing.Queue = ctx.Queue()
        procs = [ctx.Process(target=load_client.run, args=(k, server.port, SECONDS, results)) for k in range(CLIENTS)]
        t0 = time.monotonic()
        for p in procs:
            p.start()
        stats = []
        try:
            for _ in procs:
                stats.append(results.get(timeout=SECONDS + 180))
        except queue.Empty:
            pytest.fail("a load client did not report back")
        finally:
            for p in procs:
                p.join(timeout=30)
                if p.is_alive():
                    p.kill()
                    p.join()
            results.close()
            results.join_thread()
            stop.set()
            sampler.join()
        elapsed = time.monotonic() - t0
        hwm_kib = _status_kib(server.pid, "VmHWM")
        info = server.info()
        assert server.proc is not None
        assert server.proc.poll() is None, "the server died under load"
        assert server.terminate() == 0

    lat = [x for s in stats for x in s["latencies_ms"]]
    total = {k: sum(s[k] for s in stats) for k in ("requests", "ok", "not_modified", "bad_as_expected", "bytes")}
    report = {
        "seconds": round(elapsed, 1),
        "clients": CLIENTS,
        **total,
        "requests_per_s": round(total["requests"] / elapsed, 1),
        "status_5xx": sum(s["status_5xx"] for s in stats),
        "dropped_connections": sum(len(s["dropped"]) for s in stats),
        "mismatches": sum(len(s["mismatches"]) for s in stats),
        "unexpected": sum(len(s["unexpected"]) for s in stats),
        "latency_ms": {"p50": round(_percentile(lat, 0.50), 2), "p90": round(_percentile(lat, 0.90), 2),
                       "p99": round(_percentile(lat, 0.99), 2), "max": round(max(lat, default=0), 2)},
        "rss_mib": {"baseline": round(baseline_kib / 1024, 1), "peak_sampled": round(max(peak_sampled) / 1024, 1),
                    "peak_vmhwm": round(hwm_kib / 1024, 1),
                    "bound": round((baseline_kib * 1024 + CACHE_BYTES + MARGIN_BYTES) / 2**20, 1)},
        "cache": info["cache"],
    }  # fmt: skip
    (REPO / "build-deploy").mkdir(exist_ok=True)
    (REPO / "build-deploy" / "load-report.json").write_text(json.dumps(report, indent=2) + "\n")
    with capsys.disabled():
        print(f"\nmixed load: {json.dumps({k: v for k, v in report.items() if k != 'cache'})}")

    problems = [x for s in stats for x in s["unexpected"] + s["dropped"] + s["mismatches"]]
    assert report["status_5xx"] == 0, problems[:10]
    assert report["dropped_connections"] == 0, problems[:10]
    assert report["mismatches"] == 0, problems[:10]
    assert report["unexpected"] == 0, problems[:10]
    assert total["requests"] > 0
    assert total["bad_as_expected"] > 0
    assert total["not_modified"] > 0
    # The bound was exercised: more was generated than the cache holds, so it evicted.
    assert info["cache"]["evictions"] > 0, info["cache"]
    assert info["cache"]["bytes"] <= CACHE_BYTES, info["cache"]
    assert hwm_kib * 1024 <= baseline_kib * 1024 + CACHE_BYTES + MARGIN_BYTES, report["rss_mib"]
