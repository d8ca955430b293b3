"""One client process of the mixed load test (test_load.py): a keep-alive connection issuing a mix of cache hits,
misses, prefixes, HEAD and conditional requests in every format and dtype, and bad requests, until a deadline.

Every success is checked byte for byte (after decoding) against ppj.generate in this process; the figures go back to
the test as a plain dict.
"""

from __future__ import annotations

import http.client
import json
import random
import time

#: (count, seed, dtype, format): requests every client repeats, so most of them are cache hits.
POPULAR = [
    (1024, 7, "float32", "bin"),
    (4096, 1, "float64", "npy"),
    (256, 2, "uint32", "json"),
    (1000, 3, "float32", "csv"),
    (65536, 4, "float32", "bin"),
    (16384, 5, "uint32", "npy"),
    (64, 6, "float64", "json"),
    (4096, 8, "float64", "csv"),
]
#: Bad requests and the status they must get (all problem+json).
BAD = [
    ("/v1/samples?count=-1", 400),
    ("/v1/samples?count=abc", 400),
    ("/v1/samples?count=10&dtype=float16", 400),
    ("/v1/samples?count=10&format=xml", 400),
    ("/v1/samples?count=10&seed=18446744073709551616", 400),
    ("/v1/samples?count=2&offset=4294967295", 400),
    ("/v1/samples?count=99999999999999999999", 400),
    ("/v1/nothing", 404),
]
DTYPES = ("float32", "float64", "uint32")
FORMATS = ("json", "npy", "bin", "csv")


def _check(fmt: str, dtype: str, count: int, seed: int, body: bytes) -> bool:
    import numpy as np
    from deploy_support import decode, expected

    want = expected(count, seed=seed, dtype=dtype)
    got = decode(fmt, dtype, body)
    return got.dtype == want.dtype and got.shape == want.shape and bool(np.array_equal(got, want))


def run(worker: int, port: int, seconds: float, result_queue) -> None:
    rng = random.Random(1000 + worker)
    stats: dict = {
        "worker": worker,
        "requests": 0,
        "ok": 0,
        "not_modified": 0,
        "bad_as_expected": 0,
        "status_5xx": 0,
        "unexpected": [],
        "dropped": [],
        "mismatches": [],
        "latencies_ms": [],
        "bytes": 0,
    }
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    etags: dict[str, str] = {}
    next_seed = 10**9 * (worker + 1)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        r = rng.random()
        method, headers, want_status = "GET", {}, 200
        check: tuple | None = None
        if r < 0.10:
            path, want_status = rng.choice(BAD)
        else:
            if r < 0.50:
                count, seed, dtype, fmt = rng.choice(POPULAR)
            elif r < 0.60:  # a prefix of a popular sequence: served from the cached longer one
                count, seed, dtype, fmt = rng.choice(POPULAR)
                count = rng.randint(1, count)
            else:  # a new seed: a miss, large enough in bin/npy to push the cache past its bound
                fmt, dtype = rng.choice(FORMATS), rng.choice(DTYPES)
                count = rng.choice([1, 100, 4096] if fmt in ("json", "csv") else [1, 4096, 65536, 262144, 524288])
                seed, next_seed = next_seed, next_seed + 1
            path = f"/v1/samples?count={count}&seed={seed}&dtype={dtype}&format={fmt}"
            check = (fmt, dtype, count, seed)
            if r > 0.97:
                method, check = "HEAD", None
            elif path in etags and rng.random() < 0.3:
                headers, want_status, check = {"If-None-Match": etags[path]}, 304, None
        t0 = time.perf_counter()
        try:
            conn.request(method, path, headers=headers)
            resp = conn.getresponse()
            body = resp.read()
        except (OSError, http.client.HTTPException) as exc:
            stats["dropped"].append(f"{method} {path}: {exc!r}")
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
            continue
        stats["latencies_ms"].append((time.perf_counter() - t0) * 1000)
        stats["requests"] += 1
        stats["bytes"] += len(body)
        if resp.status >= 500:
            stats["status_5xx"] += 1
        if resp.status != want_status:
            stats["unexpected"].append(f"{method} {path}: {resp.status} (wanted {want_status}) {body[:200]!r}")
        elif want_status >= 400:
            ctype = resp.getheader("Content-Type", "")
            doc = json.loads(body) if ctype.startswith("application/problem+json") else {}
            if doc.get("status") == resp.status:
                stats["bad_as_expected"] += 1
            else:
                stats["unexpected"].append(f"{path}: {resp.status} not problem+json: {ctype} {body[:200]!r}")
        elif want_status == 304:
            stats["not_modified"] += 1
        else:
            stats["ok"] += 1
            if method == "GET" and resp.getheader("ETag"):
                etags[path] = resp.getheader("ETag")
            if check is not None and not _check(*check, body):
                stats["mismatches"].append(path)
        if resp.getheader("Connection", "").lower() == "close":
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    conn.close()
    for key in ("unexpected", "dropped", "mismatches"):
        stats[key] = stats[key][:20] + ([f"... {len(stats[key]) - 20} more"] if len(stats[key]) > 20 else [])
    result_queue.put(stats)
