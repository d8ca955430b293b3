"""The trade: time per sample at N = 4^8 against the integration error, for every method, backend and dtype (the core
program's figures into a ready buffer, and Python's with a new array per call)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import core, plots, report, timing
from ppj_bench.accuracy.integration import INTEGRANDS
from ppj_bench.accuracy.sources import MAX_N, jittered
from ppj_bench.accuracy.study import Context, Study, fmt


def trade_timings(ppj: Any, binary: Path | None, runs: int, tick: Callable[[], None]) -> dict[str, Any]:
    n = MAX_N
    out: dict[str, Any] = {"count": n, "core": {}, "python": {}}
    if binary is not None:
        for dtype in ("float32", "float64"):
            result, _ = core.run_timing(
                binary,
                [
                    "--counts",
                    str(n),
                    "--runs",
                    str(runs),
                    "--dtype",
                    dtype,
                    "--no-one-time",
                    "--methods",
                    "paper-cpu-pj,cpu-reference,cpu,cpu-index,vulkan-level,vulkan-index,cpu-reference-pmj02,"
                    "cpu-pmj02,vulkan-pmj02",
                ],
            )
            for row in result["results"]:
                # The published loop writes doubles whatever the dtype: it is timed once, as float64.
                if "median_ms" in row and not (row["method"] == "paper-cpu-pj" and dtype != "float64"):
                    out["core"][f"{row['method']} {dtype}"] = row["median_ms"]
            tick()
    from scipy.stats import qmc

    methods: dict[str, Callable[[], Any]] = {
        "sobol float64": lambda: qmc.Sobol(d=2, scramble=True).random(n),
        "numpy-random float32": lambda: np.random.default_rng().random((n, 2), dtype=np.float32),
        "numpy-random float64": lambda: np.random.default_rng().random((n, 2)),
        "jittered float64": lambda: jittered(256, np.random.default_rng()),
    }
    if ppj is not None:
        available = {b["name"] for b in ppj.backends() if b["available"]}
        for backend in ("auto", "cpu", "vulkan"):
            if backend in available:
                for dtype in ("float32", "float64"):
                    methods[f"ppj.generate {backend} {dtype}"] = functools.partial(
                        ppj.generate, n, dtype=dtype, backend=backend
                    )
                    if "pmj02-1" in getattr(ppj, "ALGORITHMS", ()):
                        methods[f"ppj.generate pmj02-1 {backend} {dtype}"] = functools.partial(
                            ppj.generate, n, dtype=dtype, backend=backend, algorithm="pmj02-1"
                        )
    measured = timing.interleaved(methods, runs, 1e-3)
    tick()
    for name, figures in measured.items():
        if "median_ms" in figures:
            out["python"][name] = figures["median_ms"]
    return out


def trade_points(timings: dict[str, Any], integ: dict[str, Any]) -> list[dict[str, Any]]:
    """(label, ns per sample, error source) for every timed method."""
    n = timings["count"]
    key = str(n)

    def error_of(method: str) -> dict[str, float] | None:
        m = integ["methods"].get(method)
        return {k: v["rmse_at_powers"][key] for k, v in m.items()} if m else None

    points = []
    for name, ms in timings["core"].items():
        method, dtype = name.rsplit(" ", 1)
        family = "pmj02-1" if method.endswith("-pmj02") else "pj-1"
        source = "paper-cpu-pj" if method == "paper-cpu-pj" else (f"{family}-f32" if dtype == "float32" else family)
        points.append(
            {"label": f"core {name}", "ns_per_sample": ms * 1e6 / n, "error": error_of(source), "origin": "core"}
        )
    for name, ms in timings["python"].items():
        dtype = name.rsplit(" ", 1)[1]
        if name.startswith("ppj.generate"):
            family = "pmj02-1" if "pmj02-1" in name else "pj-1"
            source = f"{family}-f32" if dtype == "float32" else family
        elif name.startswith("numpy"):
            source = "random-f32" if dtype == "float32" else "random"
        elif name.startswith("sobol"):
            source = "sobol"
        else:
            source = "jittered"
        points.append(
            {"label": f"python {name}", "ns_per_sample": ms * 1e6 / n, "error": error_of(source), "origin": "python"}
        )
    return [p for p in points if p["error"] is not None]


def plot_trade(points: list[dict[str, Any]], count: int, path: Path, title: str) -> None:
    figure = plots.figure(15, 6.0, 85)
    axes = figure.subplots(1, 2)
    ordered = sorted(points, key=lambda q: q["ns_per_sample"])
    from matplotlib import colormaps

    markers = "osD^v<>pPX*hH8d"
    # One colour family per sequence (pj-1 blue, pmj02-1 green, ...), shades and markers within it.
    families = {"pmj02": "Greens", "sobol": "Purples", "numpy": "Greys", "jittered": "Oranges", "paper": "Reds"}

    def family(label: str) -> str:
        return next((f for f in families if f in label), "pj-1")

    members: dict[str, list[str]] = {}
    for p in ordered:
        members.setdefault(family(p["label"]), []).append(p["label"])

    def color_of(label: str) -> Any:
        group = members[family(label)]
        shade = 0.45 + 0.5 * group.index(label) / (len(group) - 1) if len(group) > 1 else 0.8
        return colormaps[families.get(family(label), "Blues")](shade)

    for ax, integrand in zip(axes, ("disk", "gaussian"), strict=True):
        for i, p in enumerate(ordered):
            hollow = p["origin"] != "core"
            color = color_of(p["label"])
            ax.scatter(
                p["ns_per_sample"],
                p["error"][integrand],
                s=42,
                marker=markers[i % len(markers)],
                edgecolors=color,
                facecolors="none" if hollow else color,
                linewidths=1.4,
                label=f"{p['label']} ({p['ns_per_sample']:.3g} ns)",
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("ns per sample (median)")
        ax.set_ylabel(f"RMSE at N = {count} ({integrand})")
        ax.set_title(f"{integrand}: {INTEGRANDS[integrand][0]}", fontsize=9)
        ax.grid(True, which="major", alpha=0.3)
    axes[1].legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    figure.suptitle(
        f"The trade at N = {count}: time per sample against integration error, {title}\n"
        "(filled: C++ core into a ready buffer; hollow: Python, new array; blue pj-1, green pmj02-1)",
        fontsize=10,
    )
    figure.tight_layout()
    figure.savefig(path)


def trade(context: Context) -> dict[str, Any]:
    timings = trade_timings(context.ppj, context.binary, context.args.runs or 7, context.tick)
    return {
        "count": timings["count"],
        "timings_ms": timings,
        "points": trade_points(timings, context.result["integration"]),
    }


def section(result: dict[str, Any]) -> list[str]:
    body = [
        [p["label"], f"{p['ns_per_sample']:.2f}", fmt(p["error"]["disk"]), fmt(p["error"]["gaussian"])]
        for p in sorted(result["points"], key=lambda q: q["ns_per_sample"])
    ]
    return [
        f"## The trade at N = {result['count']}: ns per sample (median) against RMSE",
        "",
        "(Each RMSE's spread over sets of seeds and its kurtosis: the RMSE tables, at the same N.)",
        "",
        report.table(["method", "ns/sample", "RMSE disk", "RMSE gaussian"], body),
        "",
    ]


def _plots(context: Context, directory: Path) -> list[Path]:
    path = directory / f"{context.label}-trade.png"
    result = context.result["trade"]
    info = context.info
    plot_trade(result["points"], result["count"], path, f"{info['cpu']} ({info['cpu_count']} CPUs)")
    return [path]


STUDY = Study(
    key="trade",
    phase="trade timings",
    steps=lambda c: (2 if c.binary is not None else 0) + 1,
    run=trade,
    section=section,
    plots=_plots,
    images=("![the trade]({stem}-trade.png)",),
)
