"""``ppj bench``: four coordinates per sample, timed from Python in one interleaved run.

At N = 4^10 samples of two pairs (x0, y0, x1, y1), float32 into a ready buffer (``out=``), cpu backend on its
threads (all the CPUs the process may use unless PPJ_CPU_THREADS says otherwise; the run records how many):
sobol-1 (one 4D domain: one index, no shuffle) beside pmj02-1 padded (pair 1 at a shuffled index of its own
sequence), the same on vulkan where it is available, and scipy's scrambled Sobol' in d = 4 (``random_base2(20)``:
the same 2^20 points of four coordinates, float64, a new array) as the peer. A run with a smaller --max-level
times 4^max-level samples instead (the smoke test), and says so.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from ppj_bench import timing

LEVEL = 10
COUNT = 4**LEVEL
TARGET = 10.0  # scipy over cpu sobol-1: at least this

METHODS = {
    "cpu sobol-1 d2 out": "ppj.generate(n, backend='cpu', algorithm='sobol-1', dimensions=2, out=buf)",
    "cpu pmj02-1 d2 out": "ppj.generate(n, backend='cpu', algorithm='pmj02-1', dimensions=2, out=buf)",
    "vulkan sobol-1 d2 out": "ppj.generate(n, backend='vulkan', algorithm='sobol-1', dimensions=2, out=buf)",
    "vulkan pmj02-1 d2 out": "ppj.generate(n, backend='vulkan', algorithm='pmj02-1', dimensions=2, out=buf)",
    "scipy sobol d4": "scipy.stats.qmc.Sobol(d=4, scramble=True).random_base2(20)",
}


def available(ppj: Any) -> bool:
    return ppj is not None and "sobol-1" in getattr(ppj, "ALGORITHMS", ())


def methods(ppj: Any, vulkan: bool, count: int = COUNT) -> dict[str, Callable[[], Any]]:
    import numpy as np
    from scipy.stats import qmc

    buf = np.empty((count, 2, 2), dtype=np.float32)

    def into_buffer(backend: str, algorithm: str) -> Callable[[], Any]:
        return lambda: ppj.generate(count, backend=backend, algorithm=algorithm, dimensions=2, out=buf)

    out: dict[str, Callable[[], Any]] = {}
    for backend in ("cpu", "vulkan") if vulkan else ("cpu",):
        for algorithm in ("sobol-1", "pmj02-1"):
            name = f"{backend} {algorithm} d2 out"
            if name in METHODS:
                out[name] = into_buffer(backend, algorithm)
    m = (count - 1).bit_length()
    out["scipy sobol d4"] = lambda: qmc.Sobol(d=4, scramble=True).random_base2(m)
    return out


def run(ppj: Any, vulkan: bool, runs: int, tick: Callable[[], None], count: int = COUNT) -> dict[str, Any]:
    """The timings and the ratios to cpu sobol-1; the ratio with a target is scipy's (at 4^10)."""
    measured = timing.interleaved(methods(ppj, vulkan, count), runs, 0.05, tick)
    base = measured.get("cpu sobol-1 d2 out", {}).get("median_ms")
    rows = []
    for name, figures in measured.items():
        row = {"method": name, "what": METHODS[name], **figures}
        if base and "median_ms" in figures:
            row["over_cpu_sobol1"] = figures["median_ms"] / base
            row["ns_per_sample"] = figures["median_ms"] * 1e6 / count
        rows.append(row)
    scipy_ratio = next((r.get("over_cpu_sobol1") for r in rows if r["method"] == "scipy sobol d4"), None)
    return {
        "count": count,
        "threads": os.environ.get("PPJ_CPU_THREADS") or str(len(os.sched_getaffinity(0))),
        "rows": rows,
        "scipy_over_sobol1": scipy_ratio,
        "target": TARGET,
        "met": count == COUNT and scipy_ratio is not None and scipy_ratio >= TARGET,
    }


def steps(runs: int) -> int:
    return runs


def markdown(result: dict[str, Any], table: Callable[[list[str], list[list[str]]], str]) -> str:
    body = []
    for r in result["rows"]:
        if "median_ms" not in r:
            body.append([r["method"], "error: " + r.get("error", ""), "", "", r["what"]])
            continue
        ratio = r.get("over_cpu_sobol1")
        body.append(
            [
                r["method"],
                f"{r['median_ms']:.3f} ({r['min_ms']:.3f})",
                f"{r.get('ns_per_sample', 0.0):.2f}",
                f"{ratio:.2f}x" if ratio is not None else "-",
                f"`{r['what']}`",
            ]
        )
    ratio = result["scipy_over_sobol1"]
    verdict = "not measured" if ratio is None else f"{ratio:.1f}x ({'met' if result['met'] else 'missed'})"
    if result["count"] != COUNT:
        verdict = f"{ratio:.1f}x at {result['count']} samples (the target is for 4^{LEVEL})" if ratio else verdict
    return "\n".join(
        [
            f"## Four coordinates per sample: {result['count']} samples of two pairs, float32, from Python "
            f"(ms, median (minimum); cpu threads: {result['threads']})",
            "",
            table(["method", "ms", "ns / sample", "/ cpu sobol-1", "call"], body),
            "",
            f"scipy Sobol' d=4 over cpu sobol-1 `dimensions=2`: {verdict}; target >= {result['target']:g}x.",
            "",
        ]
    )
