"""Interleaved timing of Python callables: the same rules as the core benchmark.

Every run times each method once, in an order that rotates from run to run; a run repeats the
call until it lasts about ``target_s`` (small counts), and the time per call is kept. With
``warm``, each timed run follows one untimed call of the same method (as the core benchmark
does), so a method does not pay for the state the previous one left (cold caches, a thread pool
asleep after a long single-threaded method). Median and minimum over the runs are reported.
"""

from __future__ import annotations

import gc
import math
import statistics
import time
from collections.abc import Callable, Mapping
from typing import Any


def calibrate(fn: Callable[[], Any], target_s: float) -> int:
    fn()  # warm-up: first-call costs (imports, backend creation) are not the steady state
    start = time.perf_counter()
    fn()
    one = time.perf_counter() - start
    if one <= 0:
        return 1000
    return max(1, min(100_000, math.ceil(target_s / one)))


def time_call(fn: Callable[[], Any], reps: int) -> float:
    start = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - start) / reps


def interleaved(
    methods: Mapping[str, Callable[[], Any]],
    runs: int,
    target_s: float,
    tick: Callable[[], None] | None = None,
    warm: bool = False,
) -> dict[str, dict[str, Any]]:
    """{name: {median_ms, min_ms, runs_ms, calls_per_run}} (or {error} for a method that raised)."""
    names = list(methods)
    reps: dict[str, int] = {}
    errors: dict[str, str] = {}
    for name in names:
        try:
            reps[name] = calibrate(methods[name], target_s)
        except Exception as error:  # a method that cannot run here is reported, not fatal
            errors[name] = f"{type(error).__name__}: {error}"
    samples: dict[str, list[float]] = {name: [] for name in names}
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for run in range(runs):
            for k in range(len(names)):
                name = names[(k + run) % len(names)]
                if name in errors:
                    continue
                if warm:
                    methods[name]()
                samples[name].append(time_call(methods[name], reps[name]) * 1e3)
            if tick is not None:
                tick()
    finally:
        if gc_was_enabled:
            gc.enable()
    out: dict[str, dict[str, Any]] = {}
    for name in names:
        if name in errors:
            out[name] = {"error": errors[name]}
        else:
            out[name] = {
                "median_ms": statistics.median(samples[name]),
                "min_ms": min(samples[name]),
                "runs_ms": samples[name],
                "calls_per_run": reps[name],
            }
    return out
