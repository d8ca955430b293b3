"""The sample cache: prefixes and windows as slices, extension, the byte bound, LRU order, coalesced misses."""

from __future__ import annotations

import asyncio
import threading

import numpy as np
import pytest

import ppj
from ppj_service.cache import SampleCache

from .conftest import app_client, decode


def figures(client):
    return client.get("/v1/info").json()["cache"]


def test_shorter_prefix_and_inner_windows_are_slices(client):
    client.get("/v1/samples?count=10000&seed=21&format=bin")
    before = figures(client)
    for query in ("count=10000", "count=500", "count=1", "count=300&offset=9000", "count=0&offset=10000"):
        r = client.get(f"/v1/samples?{query}&seed=21&format=bin")
        count = int(query.split("&")[0].split("=")[1])
        offset = int(query.split("offset=")[1]) if "offset=" in query else 0
        assert np.array_equal(decode("bin", "float32", r.content), ppj.generate(count, 21, offset=offset))
    after = figures(client)
    assert after["generations"] == before["generations"]
    assert after["misses"] == before["misses"]
    assert after["hits"] == before["hits"] + 4  # count=0 needs no cache at all


def test_a_longer_request_extends_the_prefix_by_the_missing_rows_only(client):
    client.get("/v1/samples?count=1000&seed=22&format=bin")
    before = figures(client)
    r = client.get("/v1/samples?count=3000&seed=22&format=bin")
    after = figures(client)
    assert np.array_equal(decode("bin", "float32", r.content), ppj.generate(3000, 22))
    assert after["generations"] == before["generations"] + 1
    assert after["generated_samples"] == before["generated_samples"] + 2000
    assert after["entries"] == before["entries"]  # the longer prefix replaced the shorter one
    assert after["bytes"] == before["bytes"] + 2000 * 8
    segments = client.app.state.service.cache.segments()
    assert (22, "float32", 0, 3000) in segments


def test_a_window_near_the_prefix_extends_it(client):
    client.get("/v1/samples?count=1000&seed=23")
    client.get("/v1/samples?count=500&offset=1200&seed=23")  # starts 200 past the prefix end: extend to 1700
    assert (23, "float32", 0, 1700) in client.app.state.service.cache.segments()


def test_a_far_window_is_generated_alone(client):
    offset = 2**32 - 10
    r = client.get(f"/v1/samples?count=10&offset={offset}&seed=24&dtype=uint32&format=npy")
    assert np.array_equal(decode("npy", "uint32", r.content), ppj.generate(10, 24, offset=offset, dtype="uint32"))
    f = figures(client)
    assert f["generated_samples"] == 10
    assert (24, "uint32", offset, offset + 10) in client.app.state.service.cache.segments()
    # A request inside that window is a slice of it.
    r = client.get(f"/v1/samples?count=4&offset={offset + 3}&seed=24&dtype=uint32&format=npy")
    assert np.array_equal(decode("npy", "uint32", r.content), ppj.generate(4, 24, offset=offset + 3, dtype="uint32"))
    assert figures(client)["generated_samples"] == 10


def test_dtypes_are_separate_entries(client):
    for dtype in ("float32", "float64", "uint32"):
        client.get(f"/v1/samples?count=100&seed=25&dtype={dtype}")
    segments = client.app.state.service.cache.segments()
    assert {(25, d, 0, 100) for d in ("float32", "float64", "uint32")} <= set(segments)


def test_the_byte_bound_holds_under_a_stream_of_seeds_and_lru_goes_first():
    entry = 1024 * 8  # 1024 float32 samples
    bound = 48_000  # 7/8 of it for samples: room for 5 entries
    with app_client(cache_bytes=bound) as client:
        f = figures(client)
        assert f["capacity_bytes"] + f["body_capacity_bytes"] == bound
        assert f["capacity_bytes"] // entry == 5
        for seed in range(40):
            assert client.get(f"/v1/samples?count=1024&seed={seed}&format=bin").status_code == 200
            f = figures(client)
            assert f["bytes"] <= f["capacity_bytes"]
            assert f["entries"] <= 5
        f = figures(client)
        assert f["evictions"] == 35
        assert f["bytes"] == 5 * entry
        held = [s[0] for s in client.app.state.service.cache.segments()]
        assert held == [35, 36, 37, 38, 39]
        # Touch 35 (now most recent): the next new seed evicts 36, the least recently used.
        client.get("/v1/samples?count=10&seed=35&format=bin")
        client.get("/v1/samples?count=1024&seed=100&format=bin")
        held = [s[0] for s in client.app.state.service.cache.segments()]
        assert held == [37, 38, 39, 35, 100]
        hits = figures(client)["hits"]
        client.get("/v1/samples?count=1024&seed=35&format=bin")
        assert figures(client)["hits"] == hits + 1
        misses = figures(client)["misses"]
        client.get("/v1/samples?count=1024&seed=36&format=bin")
        assert figures(client)["misses"] == misses + 1


def test_a_segment_larger_than_the_cache_is_served_not_kept():
    with app_client(cache_bytes=1000) as client:
        r = client.get("/v1/samples?count=1000&seed=3&format=bin")
        assert np.array_equal(decode("bin", "float32", r.content), ppj.generate(1000, 3))
        f = figures(client)
        assert f["bytes"] == 0 and f["entries"] == 0 and f["uncached"] == 1


def test_an_extension_too_large_to_keep_leaves_the_held_prefix():
    with app_client(cache_bytes=16_000) as client:  # 14,000 bytes for samples: 1750 float32 samples
        client.get("/v1/samples?count=1000&seed=4&format=bin")
        r = client.get("/v1/samples?count=5000&seed=4&format=bin")
        assert np.array_equal(decode("bin", "float32", r.content), ppj.generate(5000, 4))
        assert client.app.state.service.cache.segments() == [(4, "float32", 0, 1000)]
        f = figures(client)
        client.get("/v1/samples?count=1000&seed=4&format=bin")
        assert figures(client)["hits"] == f["hits"] + 1


def test_cache_of_zero_bytes_still_serves():
    with app_client(cache_bytes=0) as client:
        for _ in range(2):
            r = client.get("/v1/samples?count=50&seed=3&format=bin")
            assert np.array_equal(decode("bin", "float32", r.content), ppj.generate(50, 3))
        assert figures(client)["misses"] == 2


def test_concurrent_identical_misses_generate_once():
    """In one event loop: 32 requests for the same new sequence wait on one job while it runs."""
    release = threading.Event()
    calls = []

    def slow(count, seed, offset, dtype, out):
        calls.append((count, seed, offset, dtype))
        release.wait(30)
        return ppj.generate(count, seed, offset=offset, dtype=dtype, out=out)

    async def scenario() -> list[np.ndarray]:
        cache = SampleCache(64 << 20, slow)
        try:
            tasks = [asyncio.ensure_future(cache.get(9, 0, 100_000, "float32")) for _ in range(32)]
            await asyncio.sleep(0.05)
            assert cache.figures()["in_flight"] == 1
            release.set()
            results = await asyncio.gather(*tasks)
            f = cache.figures()
            assert (f["misses"], f["coalesced"], f["generations"], f["hits"]) == (1, 31, 1, 0)
            return results
        finally:
            cache.close()

    results = asyncio.run(scenario())
    assert len(calls) == 1
    want = ppj.generate(100_000, 9)
    assert all(np.array_equal(r, want) for r in results)


def test_a_failed_job_fails_every_waiter_and_stores_nothing():
    release = threading.Event()

    def failing(count, seed, offset, dtype, out):
        release.wait(30)
        raise ppj.BackendUnavailableError("gone")

    async def scenario() -> None:
        cache = SampleCache(1 << 20, failing)
        try:
            tasks = [asyncio.ensure_future(cache.get(1, 0, 10, "float32")) for _ in range(4)]
            await asyncio.sleep(0.02)
            release.set()
            results = await asyncio.gather(*tasks, return_exceptions=True)
            assert all(isinstance(r, ppj.BackendUnavailableError) for r in results)
            f = cache.figures()
            assert (f["entries"], f["bytes"], f["generation_failures"], f["in_flight"]) == (0, 0, 1, 0)
        finally:
            cache.close()

    asyncio.run(scenario())


@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_cached_slices_equal_fresh_generation_across_extensions(dtype):
    """A prefix grown in uneven steps, and windows cut from it, equal what the core makes directly."""

    async def scenario() -> None:
        cache = SampleCache(64 << 20, lambda c, s, o, d, out: ppj.generate(c, s, offset=o, dtype=d, out=out))
        try:
            want = ppj.generate(50_000, 77, dtype=dtype)
            for end in (1, 7, 4096, 4097, 20_000, 50_000):
                got = await cache.get(77, 0, end, dtype)
                assert np.array_equal(got, want[:end])
            for offset, count in ((0, 50_000), (123, 4567), (49_999, 1)):
                got = await cache.get(77, offset, count, dtype)
                assert np.array_equal(got, want[offset : offset + count])
        finally:
            cache.close()

    asyncio.run(scenario())


def test_both_caches_stay_within_the_bound_under_json_and_csv_too():
    bound = 200_000
    with app_client(cache_bytes=bound) as client:
        for seed in range(60):
            fmt = ("json", "csv", "bin")[seed % 3]
            r = client.get(f"/v1/samples?count={100 + seed * 37}&seed={seed}&format={fmt}")
            assert r.status_code == 200
            f = figures(client)
            assert f["bytes"] + f["body_bytes"] <= bound
            assert f["bytes"] <= f["capacity_bytes"] and f["body_bytes"] <= f["body_capacity_bytes"]
        assert f["evictions"] > 0 and f["body_evictions"] > 0


def test_a_repeated_json_request_is_sent_from_the_body_cache(client):
    url = "/v1/samples?count=1024&seed=41"
    first = client.get(url)
    before = figures(client)
    again = client.get(url)
    after = figures(client)
    assert again.content == first.content
    assert after["body_hits"] == before["body_hits"] + 1
    assert after["hits"] == before["hits"] and after["misses"] == before["misses"]
    assert np.array_equal(decode("json", "float32", again.content), ppj.generate(1024, 41))


def test_cached_requests_are_answered_while_a_generation_runs():
    """Generation runs off the event loop: while one request's samples are being made (held here until released),
    other requests are answered."""
    release = threading.Event()
    started = threading.Event()

    def gated(count, seed, offset, dtype, out):
        if seed == 666:
            started.set()
            release.wait(60)
        return ppj.generate(count, seed, offset=offset, dtype=dtype, out=out)

    with app_client(generate=gated) as client:
        client.get("/v1/samples?count=64&seed=1&format=bin")
        result = {}
        slow = threading.Thread(target=lambda: result.update(r=client.get("/v1/samples?count=100000&seed=666")))
        slow.start()
        try:
            assert started.wait(30)
            for _ in range(5):
                r = client.get("/v1/samples?count=64&seed=1&format=bin")
                assert r.status_code == 200
                assert client.get("/healthz").status_code == 200
            assert figures(client)["in_flight"] == 1  # the slow one is still being made
            assert slow.is_alive()
        finally:
            release.set()
            slow.join(60)
        assert result["r"].status_code == 200
        assert np.array_equal(decode("json", "float32", result["r"].content), ppj.generate(100000, 666))
