"""Threads: the GIL is released while generating, and concurrent calls equal serial ones."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import ppj


def test_gil_released_two_threads_overlap() -> None:
    """Thread B makes a whole call while thread A is inside its (long) call.

    If A held the GIL for its whole call, B could not run any Python between A's entry and A's
    return: B's timestamps would all come after A's end. The timestamps are taken inside the
    threads; nothing is compared with a wall-clock bound.
    """
    big = 1 << 24  # cpu-reference: one thread, a few hundred milliseconds
    stamps: dict[str, float] = {}
    a_about_to_call = threading.Event()

    def thread_a() -> None:
        a_about_to_call.set()
        stamps["a_start"] = time.perf_counter()
        ppj.generate(big, 1, dtype="uint32", backend="cpu-reference")
        stamps["a_end"] = time.perf_counter()

    def thread_b() -> None:
        a_about_to_call.wait()
        time.sleep(0.02)  # lets A take the GIL and enter the core
        stamps["b_start"] = time.perf_counter()
        ppj.generate(1 << 14, 2, dtype="uint32", backend="cpu-reference")
        stamps["b_end"] = time.perf_counter()

    for _attempt in range(3):  # a heavily loaded machine may deschedule A before its call
        threads = [threading.Thread(target=thread_a), threading.Thread(target=thread_b)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        a_about_to_call.clear()
        if stamps["b_end"] < stamps["a_end"]:
            break
    assert stamps["a_start"] < stamps["b_start"] < stamps["b_end"] < stamps["a_end"], stamps


def test_gil_released_for_every_entry_point() -> None:
    """The same with the main thread, for generate with out= and for generate_many."""
    out = np.empty((1 << 24, 2), np.uint32)
    calls = {
        "generate(out=)": lambda: ppj.generate(1 << 24, 5, dtype="uint32", backend="cpu-reference", out=out),
        "generate_many": lambda: ppj.generate_many(1 << 23, [5, 6], dtype="uint32", backend="cpu-reference"),
    }
    for name, call in calls.items():
        for _attempt in range(3):
            stamps: dict[str, float] = {}
            started = threading.Event()

            def worker(call=call, stamps=stamps, started=started) -> None:
                started.set()
                call()
                stamps["end"] = time.perf_counter()

            t = threading.Thread(target=worker)
            t.start()
            started.wait()
            time.sleep(0.02)
            ran_at = time.perf_counter()  # the main thread runs Python while the worker generates
            t.join()
            if ran_at < stamps["end"]:
                break
        assert ran_at < stamps["end"], name


def test_concurrent_calls_equal_serial(available_backends) -> None:
    rng = np.random.default_rng(1234)
    jobs = []
    for i in range(64):
        kind = i % 4
        seed = int(rng.integers(0, 2**63)) * 2 + (i & 1)
        count = int(rng.integers(0, 70_000))
        offset = int(rng.integers(0, 2**32 - count))
        backend = [*available_backends, "auto"][i % (len(available_backends) + 1)]
        dtype = ("float32", "float64", "uint32")[i % 3]
        if kind == 3:
            jobs.append(("many", count // 8, [seed, seed + 1, 7], offset, dtype, backend))
        else:
            jobs.append(("one", count, seed, offset if kind == 1 else 0, dtype, backend))

    def run(job):
        what, count, seed, offset, dtype, backend = job
        if what == "many":
            return ppj.generate_many(count, seed, offset=offset, dtype=dtype, backend=backend)
        return ppj.generate(count, seed, offset=offset, dtype=dtype, backend=backend)

    serial = [run(job) for job in jobs]
    with ThreadPoolExecutor(max_workers=8) as pool:
        for _round in range(2):
            parallel = list(pool.map(run, jobs))
            for job, a, b in zip(jobs, serial, parallel, strict=True):
                assert a.dtype == b.dtype and np.array_equal(a, b), job


def test_concurrent_out_buffers() -> None:
    outs = [np.empty((50_000, 2), np.float64) for _ in range(8)]

    def fill(i: int) -> None:
        for _ in range(5):
            ppj.generate(50_000, i, offset=i * 1000, dtype="float64", out=outs[i])

    with ThreadPoolExecutor(max_workers=8) as pool:
        list(pool.map(fill, range(8)))
    for i, out in enumerate(outs):
        assert np.array_equal(out, ppj.generate(50_000, i, offset=i * 1000, dtype="float64", backend="cpu-reference"))
