"""``ppj bench --accuracy``: what the samples are worth, and what they cost.

- integration error: RMSE over many seeds of the five integrands of the design's section 7, at
  N = 4^1..4^8, with the fitted log-log slope, for pj-1, pmj02-1, the published double/drand48 PJ
  loop, numpy random, plain jittered sampling (one sample per cell, a new set for each N) and
  scrambled Sobol;
- padded dimensions (padded.py): 4D integrands on two pairs per sample, pj-1 and pmj02-1 padded as
  built against naive padding (another seed at the same index), random and 4D Sobol;
- discrepancy: L2-star (scipy.stats.qmc.discrepancy) at powers of 4 and at the prefixes between
  them (2 * 4^k, 3 * 4^k, odd counts), where plain jittered sampling, taken in its cell order, has
  no good prefixes;
- exactness: stratification failures at 4^8..4^12 (the core benchmark's --exactness mode) for pj-1
  and for the PJ loop in double and in naive float32, and the net test of pmj02-1;
- the trade: time per sample against error at N = 4^8 for every method, backend and dtype;
- pictures: 256 samples of pj-1 and pmj02-1 beside the published loop's with the 16 x 16 grid, and
  the radially averaged power spectrum of pj-1 and pmj02-1 against random (and the others).
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import core, frames, frames_report, machine, padded, plots, report, timing
from ppj_bench.common import Progress, import_ppj, results_dir, write_json

# The design's section 7: integrands on [0, 1)^2 and their exact integrals.
INTEGRANDS: dict[str, tuple[str, Callable[[np.ndarray, np.ndarray], np.ndarray], float]] = {
    "disk": ("x^2 + y^2 < 2/pi", lambda x, y: (x * x + y * y < 2.0 / math.pi).astype(np.float64), 0.5),
    "triangle": ("y > x", lambda x, y: (y > x).astype(np.float64), 0.5),
    "step": ("x < 1/pi", lambda x, y: (x < 1.0 / math.pi).astype(np.float64), 1.0 / math.pi),
    "gaussian": ("exp(-x^2 - y^2)", lambda x, y: np.exp(-x * x - y * y), math.pi / 4.0 * math.erf(1.0) ** 2),
    "bilinear": ("x * y", lambda x, y: x * y, 0.25),
}
# PJ's RMSE at N = 1024 and the slopes, from the design's section 7.
REFERENCE_PJ_1024 = {"disk": 2.66e-3, "triangle": 2.72e-3, "step": 2.14e-3, "gaussian": 2.15e-4, "bilinear": 2.37e-4}
REFERENCE_SLOPE = {"disk": -0.75, "triangle": -0.75, "step": -0.75, "gaussian": -1.0, "bilinear": -1.0}
REFERENCE_RANDOM = (1.6e-2, -0.5)

LEVELS = list(range(1, 9))  # N = 4^1 .. 4^8
MAX_N = 4 ** LEVELS[-1]
CHUNK = 32  # seeds per block (bounded memory)
FIRST_SEED = 1

METHOD_LABELS = {
    "pj-1": "pj-1 (ppj, float64)",
    "pj-1-f32": "pj-1 (ppj, float32)",
    "pmj02-1": "pmj02-1 (ppj, float64)",
    "pmj02-1-f32": "pmj02-1 (ppj, float32)",
    "paper-cpu-pj": "PJ loop, double + drand48 (paper baseline)",
    "random": "numpy random (float64)",
    "random-f32": "numpy random (float32)",
    "jittered": "plain jittered (new set per N)",
    "sobol": "scrambled Sobol (scipy)",
}


# ---------------------------------------------------------------------------------------------
# Point sets.


def jittered(n_side: int, rng: np.random.Generator) -> np.ndarray:
    """One sample in each cell of the n x n grid, cells in scanline order (row by row)."""
    j, i = np.divmod(np.arange(n_side * n_side), n_side)
    u = rng.random((n_side * n_side, 2))
    return np.stack([(i + u[:, 0]) / n_side, (j + u[:, 1]) / n_side], axis=1)


def sobol(count: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    m = max(0, math.ceil(math.log2(max(count, 1))))
    return qmc.Sobol(d=2, scramble=True, seed=seed).random_base2(m)[:count]


class Sources:
    """Progressive point sets of `count` samples for blocks of seeds: (seeds, count, 2) float64."""

    def __init__(self, ppj: Any, binary: Path | None) -> None:
        self.ppj = ppj
        self.binary = binary

    def names(self) -> list[str]:
        names = []
        if self.ppj is not None:
            names += ["pj-1", "pj-1-f32"]
            if "pmj02-1" in getattr(self.ppj, "ALGORITHMS", ()):
                names += ["pmj02-1", "pmj02-1-f32"]
        if self.binary is not None:
            names.append("paper-cpu-pj")
        return [*names, "random", "random-f32", "sobol"]

    def block(self, name: str, count: int, first: int, seeds: int) -> np.ndarray:
        ids = range(first, first + seeds)
        if name in ("pj-1", "pj-1-f32"):
            dtype = "float64" if name == "pj-1" else "float32"
            out = self.ppj.generate_many(count, np.arange(first, first + seeds, dtype=np.uint64), dtype=dtype)
            points = np.asarray(out, dtype=np.float64)
            check_stratified(points, f"ppj.generate_many({count}, seeds {first}..{first + seeds - 1}, {dtype})")
            return points
        if name in ("pmj02-1", "pmj02-1-f32"):
            dtype = "float64" if name == "pmj02-1" else "float32"
            out = self.ppj.generate_many(
                count, np.arange(first, first + seeds, dtype=np.uint64), dtype=dtype, algorithm="pmj02-1"
            )
            points = np.asarray(out, dtype=np.float64)
            check_net(points, f"ppj.generate_many({count}, seeds {first}..{first + seeds - 1}, {dtype}, pmj02-1)")
            return points
        if name == "paper-cpu-pj":
            if self.binary is None:  # names() lists it only with the program
                raise core.CoreBenchError("the paper-cpu-pj points need the ppj_core_bench program")
            return core.points(self.binary, "paper-cpu-pj", count, first, seeds)
        if name == "random":
            return np.stack([np.random.default_rng(s).random((count, 2)) for s in ids])
        if name == "random-f32":
            return np.stack(
                [np.random.default_rng(s).random((count, 2), dtype=np.float32).astype(np.float64) for s in ids]
            )
        if name == "sobol":
            return np.stack([sobol(count, s) for s in ids])
        raise ValueError(f"unknown point source '{name}'")


class NotStratifiedError(AssertionError):
    """pj-1 output that breaks the sequence's defining property: the build under test is wrong."""


def check_stratified(points: np.ndarray, what: str) -> None:
    """Every prefix 4^k of every set holds one sample in each cell of the 2^k grid (pj-1's property).

    The error figures of a broken build would be meaningless, so they are not computed at all."""
    count = points.shape[1]
    k = 0
    while 4 ** (k + 1) <= count:
        k += 1
    for level in sorted({k, max(0, k - 1), min(k, 4)}):
        n = 4**level
        side = 2**level
        cells = np.floor(points[:, :n, 0] * side).astype(np.int64) * side + np.floor(points[:, :n, 1] * side).astype(
            np.int64
        )
        for row, c in enumerate(cells):
            if not np.array_equal(np.sort(c), np.arange(n)):
                raise NotStratifiedError(
                    f"{what}: set {row} is not stratified at its prefix 4^{level}; the ppj build under test is "
                    "broken, so no error figures are computed"
                )


def check_net(points: np.ndarray, what: str) -> None:
    """The largest power-of-two prefix 2^m (m <= 16) of every set is a (0,m,2)-net: each elementary
    interval of every shape 2^a x 2^(m-a) holds one sample (pmj02-1's property)."""
    m = min(16, int(math.log2(points.shape[1])))
    n = 2**m
    for a in range(m + 1):
        cells = np.floor(points[:, :n, 0] * 2**a).astype(np.int64) * 2 ** (m - a) + np.floor(
            points[:, :n, 1] * 2 ** (m - a)
        ).astype(np.int64)
        for row, c in enumerate(cells):
            if not np.array_equal(np.sort(c), np.arange(n)):
                raise NotStratifiedError(
                    f"{what}: set {row} is not a net at its prefix 2^{m} (intervals 2^{a} x 2^{m - a}); the ppj "
                    "build under test is broken, so no error figures are computed"
                )


def prefix_estimates(points: np.ndarray, prefixes: np.ndarray) -> np.ndarray:
    """Estimates of every integrand from the first N samples, N in prefixes: (seeds, len(prefixes), 5)."""
    x = points[..., 0]
    y = points[..., 1]
    out = np.empty((points.shape[0], len(prefixes), len(INTEGRANDS)))
    for k, (_, fn, _) in enumerate(INTEGRANDS.values()):
        sums = np.cumsum(fn(x, y), axis=1)
        out[:, :, k] = sums[:, prefixes - 1] / prefixes
    return out


def truths() -> np.ndarray:
    return np.array([value for (_, _, value) in INTEGRANDS.values()])


def slope(ns: list[int], errors: list[float]) -> float:
    return float(np.polyfit(np.log(ns), np.log(errors), 1)[0])


def integration(sources: Sources, seeds: int, tick: Callable[[], None]) -> dict[str, Any]:
    """RMSE per method, integrand and N (powers of 4, and 2 * 4^k, 3 * 4^k for progressive sets)."""
    powers = [4**k for k in LEVELS]
    between = sorted({m * 4**k for k in range(0, LEVELS[-1]) for m in (2, 3)})
    prefixes = np.array(sorted(set(powers) | set(between)))
    truth = truths()
    results: dict[str, Any] = {}
    for name in [*sources.names(), "jittered"]:
        sq = np.zeros((len(prefixes) if name != "jittered" else len(powers), len(INTEGRANDS)))
        for first in range(FIRST_SEED, FIRST_SEED + seeds, CHUNK):
            block = min(CHUNK, FIRST_SEED + seeds - first)
            if name == "jittered":
                for li, n in enumerate(powers):
                    side = math.isqrt(n)
                    pts = np.stack([jittered(side, np.random.default_rng([s, n])) for s in range(first, first + block)])
                    est = prefix_estimates(pts, np.array([n]))[:, 0, :]
                    sq[li] += ((est - truth) ** 2).sum(axis=0)
            else:
                est = prefix_estimates(sources.block(name, MAX_N, first, block), prefixes)
                sq += ((est - truth) ** 2).sum(axis=(0,))
            tick()
        rmse = np.sqrt(sq / seeds)
        ns = powers if name == "jittered" else [int(p) for p in prefixes]
        per: dict[str, Any] = {}
        for k, integrand in enumerate(INTEGRANDS):
            by_n = {int(n): float(rmse[i, k]) for i, n in enumerate(ns)}
            power_errors = [by_n[n] for n in powers]
            per[integrand] = {
                "rmse_at_powers": dict(zip([str(n) for n in powers], power_errors, strict=True)),
                "slope_4^1..4^8": slope(powers, power_errors),
                "slope_4^1..4^7": slope(powers[:7], power_errors[:7]),
                "slope_4^4..4^8": slope(powers[3:], power_errors[3:]),
            }
            if name != "jittered":
                per[integrand]["rmse_between_powers"] = {str(n): by_n[n] for n in between}
        results[name] = per
    return {"seeds": seeds, "first_seed": FIRST_SEED, "powers": powers, "methods": results}


# ---------------------------------------------------------------------------------------------
# Discrepancy and the progressive property.

DISCREPANCY_COUNTS = sorted({m * 4**k for k in range(1, 6) for m in (1, 2, 3)} | {7, 23, 100, 333, 1000, 1500, 2500})


def discrepancy(sources: Sources, seeds: int, tick: Callable[[], None]) -> dict[str, Any]:
    from scipy.stats import qmc

    top = max(DISCREPANCY_COUNTS)
    pool = 4 ** math.ceil(math.log(top, 4))
    out: dict[str, Any] = {}
    names = [n for n in sources.names() if n not in ("pj-1-f32", "pmj02-1-f32", "random-f32")] + ["jittered-prefix"]
    for name in names:
        values = np.zeros((seeds, len(DISCREPANCY_COUNTS)))
        if name == "jittered-prefix":
            for s in range(seeds):
                for i, n in enumerate(DISCREPANCY_COUNTS):
                    side = 2 ** math.ceil(math.log(n, 4) - 1e-12)
                    pts = jittered(side, np.random.default_rng([FIRST_SEED + s, n]))[:n]
                    values[s, i] = qmc.discrepancy(pts, method="L2-star")
                tick()
        else:
            pts_all = sources.block(name, pool, FIRST_SEED, seeds)
            for s in range(seeds):
                for i, n in enumerate(DISCREPANCY_COUNTS):
                    values[s, i] = qmc.discrepancy(pts_all[s, :n], method="L2-star")
                tick()
        out[name] = {str(n): float(values[:, i].mean()) for i, n in enumerate(DISCREPANCY_COUNTS)}
    return {
        "seeds": seeds,
        "counts": DISCREPANCY_COUNTS,
        "statistic": "mean over seeds of scipy.stats.qmc.discrepancy(points[:N], method='L2-star')",
        "jittered-prefix": "the first N samples of a plain jittered set of 4^ceil(log4 N) samples in scanline "
        "cell order",
        "methods": out,
    }


# ---------------------------------------------------------------------------------------------
# The trade: time per sample at N = 4^8 against error.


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


# ---------------------------------------------------------------------------------------------
# Spectrum.


def power_spectrum(points: np.ndarray, k_max: int) -> np.ndarray:
    """Mean periodogram |sum_j exp(-2 pi i k . x_j)|^2 / N over the sets, k in [-k_max, k_max]^2."""
    k = np.arange(-k_max, k_max + 1)
    total = np.zeros((len(k), len(k)))
    for pts in points:
        ex = np.exp(-2j * np.pi * np.outer(k, pts[:, 0]))
        ey = np.exp(-2j * np.pi * np.outer(k, pts[:, 1]))
        total += np.abs(ex @ ey.T) ** 2 / len(pts)
    return total / len(points)


def radial(spectrum: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k_max = spectrum.shape[0] // 2
    k = np.arange(-k_max, k_max + 1)
    r = np.sqrt(k[:, None] ** 2 + k[None, :] ** 2)
    bins = np.rint(r).astype(int)
    mask = (bins > 0) & (bins <= k_max)
    sums = np.bincount(bins[mask], weights=spectrum[mask], minlength=k_max + 1)
    counts = np.bincount(bins[mask], minlength=k_max + 1)
    radii = np.arange(1, k_max + 1)
    return radii, sums[1:] / np.maximum(counts[1:], 1)


def spectra(sources: Sources, count: int, seeds: int, tick: Callable[[], None]) -> dict[str, Any]:
    k_max = 2 * math.isqrt(count)
    out: dict[str, Any] = {"count": count, "seeds": seeds, "k_max": k_max, "methods": {}}
    names = [n for n in sources.names() if n in ("pj-1", "pmj02-1", "random", "sobol")] + ["jittered"]
    for name in names:
        if name == "jittered":
            pts = np.stack([jittered(math.isqrt(count), np.random.default_rng([s, 7])) for s in range(seeds)])
        else:
            pts = sources.block(name, count, FIRST_SEED, seeds)
        spec = power_spectrum(pts, k_max)
        radii, values = radial(spec)
        out["methods"][name] = {"radius": radii.tolist(), "power": values.tolist(), "_2d": spec}
        tick()
    return out


# ---------------------------------------------------------------------------------------------
# Plots.


def plot_rmse(integ: dict[str, Any], path: Path) -> None:
    figure = plots.figure(17, 3.9, 90)
    axes = figure.subplots(1, 5, sharex=True)
    powers = integ["powers"]
    for ax, integrand in zip(axes, INTEGRANDS, strict=True):
        for name, per in integ["methods"].items():
            if name in ("pj-1-f32", "pmj02-1-f32", "random-f32"):
                continue
            color, marker = plots.style(name)
            errs = [per[integrand]["rmse_at_powers"][str(n)] for n in powers]
            ax.plot(
                powers,
                errs,
                color=color,
                marker=marker,
                ms=4,
                lw=1.2,
                label=f"{name} ({per[integrand]['slope_4^1..4^8']:.2f})",
            )
        ax.plot([1024], [REFERENCE_PJ_1024[integrand]], "k*", ms=10, label="PJ reference @1024")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{integrand}: {INTEGRANDS[integrand][0]}", fontsize=9)
        ax.set_xlabel("N")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, loc="lower left")
    axes[0].set_ylabel(f"RMSE over {integ['seeds']} seeds")
    figure.suptitle("Integration error against sample count (fitted log-log slope in parentheses)", fontsize=10)
    figure.tight_layout()
    figure.savefig(path)


def plot_discrepancy(disc: dict[str, Any], path: Path) -> None:
    figure = plots.figure(8, 5, 100)
    axes = figure.subplots()
    counts = disc["counts"]
    for name, values in disc["methods"].items():
        color, marker = plots.style(name)
        ys = [values[str(n)] for n in counts]
        axes.plot(counts, ys, color=color, marker=marker, ms=4, lw=1.2, label=name)
    for k in range(1, 6):
        axes.axvline(4**k, color="0.85", lw=0.8, zorder=0)
    axes.set_xscale("log")
    axes.set_yscale("log")
    axes.set_xlabel("N (prefix length; grey lines: powers of 4)")
    axes.set_ylabel(f"L2-star discrepancy (mean of {disc['seeds']} seeds)")
    axes.set_title("Every prefix: discrepancy of the first N samples", fontsize=10)
    axes.grid(True, which="major", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path)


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


def plot_points(pj1: np.ndarray, paper: np.ndarray, path: Path, pmj02: np.ndarray | None = None) -> None:
    panels = [(pj1, "pj-1 (ppj), 256 samples, seed 1")]
    if pmj02 is not None:
        panels.append((pmj02, "pmj02-1 (ppj), 256 samples, seed 1"))
    panels.append((paper, "PJ loop, double + drand48, 256 samples, seed 1"))
    figure = plots.figure(4.5 * len(panels), 4.7, 90)
    axes = figure.subplots(1, len(panels))
    for ax, (pts, title) in zip(axes, panels, strict=True):
        for t in range(17):
            width = 0.8 if t % 4 == 0 else 0.3
            ax.axhline(t / 16, color="0.6", lw=width)
            ax.axvline(t / 16, color="0.6", lw=width)
        ax.scatter(pts[:, 0], pts[:, 1], s=7, color="black")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path)


def plot_spectrum(spec: dict[str, Any], path: Path) -> None:
    images = [n for n in ("pj-1", "pmj02-1", "random") if n in spec["methods"]]
    figure = plots.figure(5 * (len(images) + 1), 4.6, 85)
    axes = figure.subplots(1, len(images) + 1)
    k_max = spec["k_max"]
    for ax, name in zip(axes[:-1], images, strict=True):
        image = np.log10(np.maximum(spec["methods"][name]["_2d"], 1e-3))
        shown = ax.imshow(
            image, extent=(-k_max, k_max, -k_max, k_max), origin="lower", cmap="gray", vmin=-1.5, vmax=0.7
        )
        ax.set_title(f"{name}: mean periodogram (log10), {spec['count']} points x {spec['seeds']} sets", fontsize=8)
        ax.set_xlabel("frequency k_x")
        ax.set_ylabel("frequency k_y")
        figure.colorbar(shown, ax=ax, shrink=0.8)
    ax = axes[-1]
    for name, values in spec["methods"].items():
        color, _ = plots.style(name)
        ax.plot(values["radius"], values["power"], color=color, lw=1.4, label=name)
    ax.axhline(1.0, color="0.7", lw=0.8)
    ax.axvline(math.isqrt(spec["count"]), color="0.7", lw=0.8, ls="--")
    ax.set_xlabel("radial frequency |k| (dashed: sqrt(N))")
    ax.set_ylabel("power (random = 1)")
    ax.set_title("radially averaged power spectrum", fontsize=9)
    ax.set_ylim(0, 2.0)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path)


# ---------------------------------------------------------------------------------------------
# Markdown.


def fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3g}"


def targets(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The quality targets of pmj02-1 and of padded dimensions, as measured by this run."""
    out: list[dict[str, Any]] = []
    per = result["integration"]["methods"]
    for name in ("pmj02-1", "pj-1", "sobol"):
        if name in per:
            gaussian = per[name]["gaussian"]
            out.append(
                {
                    "what": f"{name}: gaussian slope over N = 4^1..4^7",
                    "target": "<= -1.35" if name == "pmj02-1" else "(for comparison)",
                    "value": gaussian["slope_4^1..4^7"],
                    "unit": "",
                    "met": ("yes" if gaussian["slope_4^1..4^7"] <= -1.35 else "no") if name == "pmj02-1" else "",
                }
            )
            out.append(
                {
                    "what": f"{name}: gaussian RMSE at N = 4096",
                    "target": "<= 2.5e-6" if name == "pmj02-1" else "(for comparison)",
                    "value": gaussian["rmse_at_powers"]["4096"],
                    "unit": "",
                    "met": ("yes" if gaussian["rmse_at_powers"]["4096"] <= 2.5e-6 else "no")
                    if name == "pmj02-1"
                    else "",
                }
            )
    pad = result.get("padded")
    if pad:
        for name in ("pj-1 padded", "pmj02-1 padded", "pj-1 naive", "pmj02-1 naive", "sobol-4d"):
            if name in pad["methods"]:
                ratio = pad["methods"][name][padded.PRIMARY]["ratio_to_random"]["4096"]
                target = name.endswith(" padded")
                out.append(
                    {
                        "what": f"{name}: {padded.PRIMARY} RMSE over random's at N = 4096",
                        "target": "< 0.4x" if target else "(for comparison)",
                        "value": ratio,
                        "unit": "x",
                        "met": ("yes" if ratio < 0.4 else "no") if target else "",
                    }
                )
    return out


def markdown(result: dict[str, Any], stem: str) -> str:
    integ = result["integration"]
    out = [f"# ppj bench --accuracy: {result['label']}", "", report.environment(result), ""]
    methods = [m for m in ("pj-1", "pmj02-1", "paper-cpu-pj", "random", "jittered", "sobol") if m in integ["methods"]]
    if result.get("targets"):
        body = [
            [t["what"], t["target"], fmt(t["value"]) if t["unit"] != "x" else f"{t['value']:.3f}x", t["met"]]
            for t in result["targets"]
        ]
        out += [
            "## pmj02-1 and padded dimensions against their targets",
            "",
            report.table(["figure", "target", "measured", "met"], body),
            "",
        ]
    header = ["integrand", "design: PJ @1024", "design: slope"]
    for m in methods:
        header += [f"{m} @1024", f"{m} slope"]
    body = []
    for integrand in INTEGRANDS:
        row = [
            f"{integrand} ({INTEGRANDS[integrand][0]})",
            fmt(REFERENCE_PJ_1024[integrand]),
            fmt(REFERENCE_SLOPE[integrand]),
        ]
        for m in methods:
            per = integ["methods"][m][integrand]
            row += [fmt(per["rmse_at_powers"]["1024"]), f"{per['slope_4^1..4^8']:.2f}"]
        body.append(row)
    out += [
        f"## Integration error: RMSE over {integ['seeds']} seeds at N = 1024, and the log-log slope fitted over "
        "N = 4^1..4^8",
        "",
        report.table(header, body),
        "",
        f"The design's reference for random sampling: about {REFERENCE_RANDOM[0]:.1e} at 1024 and slope "
        f"{REFERENCE_RANDOM[1]}. The fitted slope over the asymptotic range 4^4..4^8 is in the JSON.",
        "",
    ]
    for integrand in INTEGRANDS:
        header = ["N", *methods]
        body = []
        for n in integ["powers"]:
            body.append([str(n)] + [fmt(integ["methods"][m][integrand]["rmse_at_powers"][str(n)]) for m in methods])
        out += [f"### RMSE, {integrand} ({INTEGRANDS[integrand][0]})", "", report.table(header, body), ""]
    if result.get("padded"):
        out += padded.markdown(result["padded"], report.table)
    if result.get("frames"):
        out += frames_report.markdown(result["frames"], report.table)
    disc = result.get("discrepancy")
    if disc:
        names = list(disc["methods"])
        body = [
            [str(n) + (" (4^k)" if 4 ** round(math.log(n, 4)) == n else "")]
            + [f"{disc['methods'][m][str(n)]:.3e}" for m in names]
            for n in disc["counts"]
        ]
        out += [
            f"## L2-star discrepancy of the first N samples (mean of {disc['seeds']} seeds)",
            "",
            f"`jittered-prefix`: {disc['jittered-prefix']}.",
            "",
            report.table(["N", *names], body),
            "",
        ]
    exact = result.get("exactness")
    if exact:
        levels = None
        body = []
        for s in exact["subjects"]:
            if not s.get("available"):
                body.append([s["name"], "unavailable: " + s.get("reason", "")])
                continue
            levels = [lv["level"] for lv in s["levels"]]
            body.append([s["name"]] + [f"{lv['failures']} / {lv['duplicated_per_seed']:.1f}" for lv in s["levels"]])
        if levels:
            out += [
                f"## Exactness: stratification failures at the prefixes 4^k ({exact['seeds']} sequences each)",
                "",
                "Each cell: cells of the 2^k x 2^k grid not holding exactly one sample, summed over the sequences "
                "/ duplicated cells per sequence. The seed paper's summary reports about 1, 8, 62, 534 duplicated "
                "cells at 4^8..4^11 for PJ written in float32.",
                "",
                report.table(["method"] + [f"4^{k}" for k in levels], body),
                "",
            ]
    trade = result.get("trade")
    if trade:
        body = [
            [p["label"], f"{p['ns_per_sample']:.2f}", fmt(p["error"]["disk"]), fmt(p["error"]["gaussian"])]
            for p in sorted(trade["points"], key=lambda q: q["ns_per_sample"])
        ]
        out += [
            f"## The trade at N = {trade['count']}: ns per sample (median) against RMSE",
            "",
            report.table(["method", "ns/sample", "RMSE disk", "RMSE gaussian"], body),
            "",
        ]
    out += [
        "## Plots",
        "",
        "![RMSE against N](accuracy-rmse.png)",
        "",
        "![discrepancy of every prefix](accuracy-discrepancy.png)",
        "",
        "![padded dimensions: 4D error](accuracy-padded.png)",
        "",
        f"![the trade]({stem}-trade.png)",
        "",
        "![256 samples with the 16x16 grid](accuracy-points.png)",
        "",
        "![power spectra](accuracy-spectrum.png)",
        "",
    ]
    return "\n".join(out)


# ---------------------------------------------------------------------------------------------


def run(args: argparse.Namespace, command: str) -> int:
    ppj = import_ppj()
    if ppj is None:
        print("ppj bench --accuracy: needs the ppj package", file=sys.stderr)
        return 1
    info = machine.describe(ppj)
    label = args.machine or machine.label(info)
    directory = results_dir(args.out_dir)
    try:
        binary: Path | None = core.find(args.core_bench)
    except core.CoreBenchError as error:
        print(f"ppj bench: {error}; the paper baseline, exactness and core timings are skipped", file=sys.stderr)
        binary = None
    sources = Sources(ppj, binary)
    seeds = args.seeds
    disc_seeds = 8 if args.quick else 32
    spec_seeds = 16 if args.quick else 64
    runs = args.runs or 7
    blocks = math.ceil(seeds / CHUNK)
    disc_names = len([n for n in sources.names() if not n.endswith("-f32")]) + 1
    spec_names = len([n for n in sources.names() if n in ("pj-1", "pmj02-1", "random", "sobol")]) + 1
    total = (len(sources.names()) + 1) * blocks + disc_names * disc_seeds + padded.steps(ppj, seeds)
    total += 1 + 3 + spec_names + frames.steps(ppj, args.quick)
    progress = Progress(not args.no_progress, total, "ppj bench --accuracy")
    tick, phase = progress.tick, progress.phase

    result: dict[str, Any] = {"benchmark": "ppj bench --accuracy", "label": label, "command": command, "machine": info}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=UserWarning)  # scipy's balance warning for Sobol prefixes
        try:
            phase("integration error")
            result["integration"] = integration(sources, seeds, tick)
            if padded.available(ppj):
                phase("padded dimensions")
                result["padded"] = padded.integration_4d(ppj, seeds, tick)
            if frames.available(ppj):
                phase("frames")
                result["frames"] = frames.run(ppj, args.quick, tick)
            phase("discrepancy")
            result["discrepancy"] = discrepancy(sources, disc_seeds, tick)
            if binary is not None:
                phase("exactness")
                result["exactness"], _ = core.run_json_mode(
                    binary, ["--exactness", "--seeds", "2" if args.quick else "4"]
                )
            tick()
            phase("trade timings")
            timings = trade_timings(ppj, binary, runs, tick)
            result["trade"] = {
                "count": timings["count"],
                "timings_ms": timings,
                "points": trade_points(timings, result["integration"]),
            }
            result["targets"] = targets(result) + result.get("frames", {}).get("targets", [])
            phase("spectra")
            spec = spectra(sources, 1024, spec_seeds, tick)
        finally:
            progress.close()
    result["spectrum"] = {k: v for k, v in spec.items() if k != "methods"}
    result["spectrum"]["methods"] = {
        name: {"radius": m["radius"], "power": m["power"]} for name, m in spec["methods"].items()
    }

    pictures = result.get("frames", {}).pop("_pictures", None)
    written = []
    json_path = directory / f"{label}-accuracy.json"
    write_json(json_path, result)
    md_path = directory / f"{label}-accuracy.md"
    md_path.write_text(markdown(result, label) + "\n", encoding="utf-8")
    written += [json_path, md_path]
    if not args.no_plots:
        plot_rmse(result["integration"], directory / "accuracy-rmse.png")
        plot_discrepancy(result["discrepancy"], directory / "accuracy-discrepancy.png")
        plot_trade(
            result["trade"]["points"],
            result["trade"]["count"],
            directory / f"{label}-trade.png",
            f"{info['cpu']} ({info['cpu_count']} CPUs)",
        )
        pj1 = np.asarray(ppj.generate(256, seed=FIRST_SEED, dtype="float64"))
        pmj02 = (
            np.asarray(ppj.generate(256, seed=FIRST_SEED, dtype="float64", algorithm="pmj02-1"))
            if "pmj02-1" in sources.names()
            else None
        )
        paper = core.points(binary, "paper-cpu-pj", 256, FIRST_SEED, 1)[0] if binary else pj1
        plot_points(pj1, paper, directory / "accuracy-points.png", pmj02)
        plot_spectrum(spec, directory / "accuracy-spectrum.png")
        if pictures:
            written += frames_report.plot(result["frames"] | {"_pictures": pictures}, directory)
        if result.get("padded"):
            padded.plot(result["padded"], directory / "accuracy-padded.png")
            written.append(directory / "accuracy-padded.png")
        written += [
            directory / n
            for n in (
                "accuracy-rmse.png",
                "accuracy-discrepancy.png",
                f"{label}-trade.png",
                "accuracy-points.png",
                "accuracy-spectrum.png",
            )
        ]
    if args.json:
        write_json(Path(args.json), result)
        written.append(Path(args.json))
    print(markdown(result, label).split("## Plots", 1)[0].rstrip())
    print()
    for path in written:
        print(f"wrote {path}")
    return 0
