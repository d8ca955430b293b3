"""``ppj bench --accuracy``, padded dimensions: 4D integrands on two pairs per sample.

Each sample is (x0, y0, x1, y1): pair 0 and pair 1 of ``ppj.generate_many(N, seeds, algorithm=A,
dimensions=2)`` (pair 1 decorrelated from pair 0 by its own seed and an Owen-scrambled index,
docs/ALGORITHM.md "Padded dimensions"). Against:

- naive padding of the same algorithm: pair 1 = the sequence of another seed at the same index,
  no index shuffle (what a caller gets by asking for two seeds and putting them side by side);
- random: numpy's generator, (N, 4);
- sobol-4d: scipy's scrambled Sobol in 4 dimensions (one 4D low-discrepancy set, for reference).

RMSE over the seeds at the prefixes N = 4^1..4^8 (every method is progressive), log-log slopes, and
each method's RMSE over random's. For independently shuffled, well-stratified pairs the error of a
product g(pair 0) * g(pair 1) tends to that of random sampling of the product of the centred parts,
so the ratio to random tends to Var(g) / sqrt(Var(f)) ("theory" below).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import seedstats

LEVELS = list(range(1, 9))  # N = 4^1 .. 4^8
MAX_N = 4 ** LEVELS[-1]
CHUNK = 32
FIRST_SEED = 1
# Pair 1 of naive padding: the sequence of seed ^ NAIVE_SEED_XOR (never a seed of another row here).
NAIVE_SEED_XOR = 0x9E3779B97F4A7C15

_G = math.sqrt(math.pi) / 2 * math.erf(1.0)  # integral of exp(-x^2) over [0, 1)
_G2 = math.sqrt(math.pi / 8) * math.erf(math.sqrt(2.0))  # integral of exp(-2 x^2) over [0, 1)


def _gauss(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.exp(-x * x - y * y)
    return out


# name -> (formula, per-pair factor g, integral of g over [0,1)^2, integral of g^2).
# f(x0, y0, x1, y1) = g(x0, y0) * g(x1, y1): its integral is I^2, its variance E2^2 - I^4.
INTEGRANDS_4D: dict[str, tuple[str, Callable[[np.ndarray, np.ndarray], np.ndarray], float, float]] = {
    "gaussian x gaussian": ("exp(-x0^2 - y0^2) * exp(-x1^2 - y1^2)", _gauss, _G * _G, _G2 * _G2),
    "bilinear x bilinear": ("x0 * y0 * x1 * y1", lambda x, y: x * y, 0.25, 1.0 / 9.0),
}
PRIMARY = "gaussian x gaussian"  # the integrand; the ratio targets are about this one

METHODS = {
    "pj-1 padded": "pj-1, pairs 0 and 1 of generate_many(..., algorithm='pj-1', dimensions=2)",
    "pmj02-1 padded": "pmj02-1, pairs 0 and 1 of generate_many(..., algorithm='pmj02-1', dimensions=2)",
    "pj-1 naive": "pj-1 of seed s beside pj-1 of another seed, same index (no shuffle)",
    "pmj02-1 naive": "pmj02-1 of seed s beside pmj02-1 of another seed, same index (no shuffle)",
    "random": "numpy.random.default_rng([s, 4]).random((N, 4))",
    "sobol-4d": "scipy.stats.qmc.Sobol(d=4, scramble=True, seed=s)",
}


def theory_ratio(integrand: str) -> float:
    """RMSE over random's for independently paired, exactly integrated pairs: Var(g) / sqrt(Var(f))."""
    _, _, mean, square = INTEGRANDS_4D[integrand]
    var_g = square - mean * mean
    var_f = square * square - mean**4
    return var_g / math.sqrt(var_f)


def block(ppj: Any, name: str, count: int, first: int, seeds: int) -> np.ndarray:
    """Points (seeds, count, 4) as float64: (x0, y0, x1, y1)."""
    ids = np.arange(first, first + seeds, dtype=np.uint64)
    if name.endswith(" padded"):
        algorithm = name.split(" ")[0]
        out = ppj.generate_many(count, ids, dtype="float64", algorithm=algorithm, dimensions=2)
        return np.asarray(out, dtype=np.float64).reshape(seeds, count, 4)
    if name.endswith(" naive"):
        algorithm = name.split(" ")[0]
        pair0 = ppj.generate_many(count, ids, dtype="float64", algorithm=algorithm)
        pair1 = ppj.generate_many(count, ids ^ np.uint64(NAIVE_SEED_XOR), dtype="float64", algorithm=algorithm)
        return np.concatenate([np.asarray(pair0), np.asarray(pair1)], axis=2)
    if name == "random":
        return np.stack([np.random.default_rng([int(s), 4]).random((count, 4)) for s in ids])
    if name == "sobol-4d":
        from scipy.stats import qmc

        m = math.ceil(math.log2(count))
        return np.stack([qmc.Sobol(d=4, scramble=True, seed=int(s)).random_base2(m)[:count] for s in ids])
    raise ValueError(f"unknown 4D point source '{name}'")


def available(ppj: Any) -> bool:
    """Whether this ppj has padded dimensions (and so ppj.ALGORITHMS)."""
    return ppj is not None and hasattr(ppj, "ALGORITHMS")


def names(ppj: Any) -> list[str]:
    algorithms = ppj.ALGORITHMS
    return [n for n in METHODS if n.split(" ")[0] not in ("pj-1", "pmj02-1") or n.split(" ")[0] in algorithms]


def slope(ns: list[int], errors: list[float]) -> float:
    return float(np.polyfit(np.log(ns), np.log(errors), 1)[0])


def integration_4d(ppj: Any, seeds: int, tick: Callable[[], None]) -> dict[str, Any]:
    """RMSE of every 4D integrand at the prefixes 4^k, per method; ratios to random."""
    powers = [4**k for k in LEVELS]
    prefixes = np.array(powers)
    truth = np.array([mean * mean for (_, _, mean, _) in INTEGRANDS_4D.values()])
    methods: dict[str, Any] = {}
    for name in names(ppj):
        sq = np.zeros((len(powers), len(INTEGRANDS_4D)))
        errors = np.zeros((seeds, *sq.shape))  # per seed, for the spread and the kurtosis (seedstats)
        for first in range(FIRST_SEED, FIRST_SEED + seeds, CHUNK):
            size = min(CHUNK, FIRST_SEED + seeds - first)
            pts = block(ppj, name, MAX_N, first, size)
            for k, (_, g, _, _) in enumerate(INTEGRANDS_4D.values()):
                values = g(pts[..., 0], pts[..., 1]) * g(pts[..., 2], pts[..., 3])
                sums = np.cumsum(values, axis=1)[:, prefixes - 1] / prefixes
                sq[:, k] += ((sums - truth[k]) ** 2).sum(axis=0)
                errors[first - FIRST_SEED : first - FIRST_SEED + size, :, k] = sums - truth[k]
            tick()
        rmse = np.sqrt(sq / seeds)
        methods[name] = {
            integrand: {
                "rmse_at_powers": {str(n): float(rmse[i, k]) for i, n in enumerate(powers)},
                "slope_4^1..4^8": slope(powers, list(rmse[:, k])),
                "stats_at_powers": {str(n): seedstats.summary(errors[:, i, k], truth[k]) for i, n in enumerate(powers)},
                "slope_4^4..4^8": slope(powers[3:], list(rmse[3:, k])),
            }
            for k, integrand in enumerate(INTEGRANDS_4D)
        }
    for per in methods.values():
        for integrand, values in per.items():
            base = methods["random"][integrand]["rmse_at_powers"]
            values["ratio_to_random"] = {n: e / base[n] for n, e in values["rmse_at_powers"].items()}
    return {
        "seeds": seeds,
        "first_seed": FIRST_SEED,
        "powers": powers,
        "integrands": {name: formula for name, (formula, _, _, _) in INTEGRANDS_4D.items()},
        "theory_ratio_to_random": {name: theory_ratio(name) for name in INTEGRANDS_4D},
        "what": METHODS,
        "methods": methods,
    }


def steps(ppj: Any, seeds: int) -> int:
    """Progress steps of integration_4d."""
    return len(names(ppj)) * math.ceil(seeds / CHUNK) if available(ppj) else 0


def markdown(result: dict[str, Any], table: Callable[[list[str], list[list[str]]], str]) -> list[str]:
    """The section of the accuracy report: RMSE, slopes and ratios at N = 4096 and 65536."""
    methods = list(result["methods"])
    out = [
        f"## Padded dimensions: 4D integrands on two pairs per sample (RMSE over {result['seeds']} seeds)",
        "",
        seedstats.NOTE,
        "",
    ]
    for integrand, formula in result["integrands"].items():
        body = []
        for name in methods:
            per = result["methods"][name][integrand]
            body.append(
                [
                    name,
                    seedstats.cell(per["stats_at_powers"]["4096"], absolute=True),
                    f"{per['ratio_to_random']['4096']:.3f}x",
                    seedstats.cell(per["stats_at_powers"]["65536"], absolute=True),
                    f"{per['ratio_to_random']['65536']:.3f}x",
                    f"{per['slope_4^1..4^8']:.2f}",
                ]
            )
        out += [
            f"### {integrand}: {formula} (theory for shuffled pairs: "
            f"{result['theory_ratio_to_random'][integrand]:.3f}x random)",
            "",
            table(
                ["method", "RMSE @4096", "/ random", "RMSE @65536", "/ random", "slope 4^1..4^8"],
                body,
            ),
            "",
        ]
    out += [f"- `{name}`: {what}" for name, what in result["what"].items() if name in methods]
    out.append("")
    return out


STYLE_4D = {
    "pj-1 padded": ("tab:blue", "o", "-"),
    "pmj02-1 padded": ("tab:green", "s", "-"),
    "pj-1 naive": ("tab:blue", "o", ":"),
    "pmj02-1 naive": ("tab:green", "s", ":"),
    "random": ("tab:gray", "x", "-"),
    "sobol-4d": ("tab:purple", "D", "-"),
}


def plot(result: dict[str, Any], path: Path) -> None:
    from ppj_bench import plots

    figure = plots.figure(13, 4.6, 90)
    axes = figure.subplots(1, len(result["integrands"]))
    powers = result["powers"]
    for ax, (integrand, formula) in zip(axes, result["integrands"].items(), strict=True):
        for name, per in result["methods"].items():
            color, marker, style = STYLE_4D.get(name, ("k", ".", "-"))
            errs = [per[integrand]["rmse_at_powers"][str(n)] for n in powers]
            ax.plot(powers, errs, color=color, marker=marker, ls=style, ms=4, lw=1.2, label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N (samples of two pairs)")
        ax.set_title(f"{integrand}: {formula}", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel(f"RMSE over {result['seeds']} seeds")
    figure.suptitle("Padded dimensions: 4D integration error (dotted: naive padding, another seed at the same index)")
    figure.tight_layout()
    figure.savefig(path)
