"""The integration error: RMSE over many seeds of the five integrands of the design's section 7, at N = 4^1..4^8 (and
the prefixes between), with the fitted log-log slope, for every point source and plain jittered sampling."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import plots, report, seedstats
from ppj_bench.accuracy.sources import CHUNK, FIRST_SEED, LEVELS, MAX_N, Sources, jittered
from ppj_bench.accuracy.study import Study, fmt, one_plot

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
        errors = np.zeros((seeds, *sq.shape))  # per seed, for the spread and the kurtosis (seedstats)
        for first in range(FIRST_SEED, FIRST_SEED + seeds, CHUNK):
            block = min(CHUNK, FIRST_SEED + seeds - first)
            if name == "jittered":
                for li, n in enumerate(powers):
                    side = math.isqrt(n)
                    pts = np.stack([jittered(side, np.random.default_rng([s, n])) for s in range(first, first + block)])
                    est = prefix_estimates(pts, np.array([n]))[:, 0, :]
                    sq[li] += ((est - truth) ** 2).sum(axis=0)
                    errors[first - FIRST_SEED : first - FIRST_SEED + block, li] = est - truth
            else:
                est = prefix_estimates(sources.block(name, MAX_N, first, block), prefixes)
                sq += ((est - truth) ** 2).sum(axis=(0,))
                errors[first - FIRST_SEED : first - FIRST_SEED + block] = est - truth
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
                "stats_at_powers": {str(n): seedstats.summary(errors[:, ns.index(n), k], truth[k]) for n in powers},
            }
            if name != "jittered":
                per[integrand]["rmse_between_powers"] = {str(n): by_n[n] for n in between}
        results[name] = per
    return {"seeds": seeds, "first_seed": FIRST_SEED, "powers": powers, "methods": results}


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


def section(integ: dict[str, Any]) -> list[str]:
    order = ("pj-1", "pmj02-1", "sobol-1", "paper-cpu-pj", "random", "jittered", "sobol")
    methods = [m for m in order if m in integ["methods"]]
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
            row += [seedstats.cell(per["stats_at_powers"]["1024"], absolute=True), f"{per['slope_4^1..4^8']:.2f}"]
        body.append(row)
    out = [
        f"## Integration error: RMSE over {integ['seeds']} seeds at N = 1024, and the log-log slope fitted over "
        "N = 4^1..4^8",
        "",
        report.table(header, body),
        "",
        f"The design's reference for random sampling: about {REFERENCE_RANDOM[0]:.1e} at 1024 and slope "
        f"{REFERENCE_RANDOM[1]}. The fitted slope over the asymptotic range 4^4..4^8 is in the JSON.",
        "",
        seedstats.NOTE,
        "",
    ]
    for integrand in INTEGRANDS:
        at = [integ["methods"][m][integrand]["stats_at_powers"] for m in methods]
        rows = [[str(n)] + [seedstats.cell(s[str(n)], absolute=True) for s in at] for n in integ["powers"]]
        out += [f"### RMSE, {integrand} ({INTEGRANDS[integrand][0]})", "", report.table(["N", *methods], rows), ""]
    return out


STUDY = Study(
    key="integration",
    phase="integration error",
    steps=lambda c: (len(c.sources.names()) + 1) * math.ceil(c.args.seeds / CHUNK),
    run=lambda c: integration(c.sources, c.args.seeds, c.tick),
    section=section,
    plots=one_plot("accuracy-rmse.png", lambda result, path: plot_rmse(result["integration"], path)),
    images=("![RMSE against N](accuracy-rmse.png)",),
)
