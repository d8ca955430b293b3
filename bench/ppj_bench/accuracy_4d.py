"""``ppj bench --accuracy``, four-dimensional domains: integrands that couple two pairs of a sample.

A renderer's integrands couple dimensions (pixel and lens, light and BSDF). With ``dimensions=2`` a sample is
(x0, y0, x1, y1), pair 0 and pair 1; with ``dimensions=4`` eight coordinates. The integrands:

- ``gaussian``: exp(-(x0^2 + y0^2 + x1^2 + y1^2)), exact G^4 with G = sqrt(pi)/2 erf(1);
- ``product``: x0 y0 x1 y1, exact 1/16;
- ``disk and x1 < y1``: 1 where x0^2 + y0^2 < 2/pi (the quarter disk of radius sqrt(2/pi) about the origin,
  area 1/2, the 2D tables' disk) and x1 < y1, else 0: exact 1/4;
- ``gaussian 8D``: exp(-(sum of the squares of all eight coordinates of dimensions=4)), two 4D gaussians (two
  sobol-1 domains), exact G^8.

Methods: pj-1 and pmj02-1 padded (``generate_many(N, seeds, algorithm=A, dimensions=2 or 4)``), sobol-1 (the
same call), scipy's scrambled Sobol' in d = 4 and d = 8 (LMS + digital shift, ``random_base2``), and numpy
random. Relative RMSE over the seeds at N = 4^1..4^7 (every method is progressive or a base-2 prefix), the slope,
and at every N the spread over independent sets of seeds and the error's kurtosis (seedstats.py).

``sobol1_check`` is sobol-1's acceptance figure: ``ppj.generate(4096, s, algorithm="sobol-1", dimensions=2)``
over seeds 0..4095 on the three 4D integrands against 1.05x scipy d=4's relative RMSE over 4096 seeds (1.70e-5,
2.13e-4, 5.21e-3), with error kurtosis below 4; scipy's d = 4 over the same seeds beside it.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import seedstats

LEVELS = list(range(1, 8))  # N = 4^1 .. 4^7
MAX_N = 4 ** LEVELS[-1]
CHUNK = 32
FIRST_SEED = 1

_G = math.sqrt(math.pi) / 2 * math.erf(1.0)  # integral of exp(-x^2) over [0, 1)
_DISK = 2.0 / math.pi  # radius^2 of the quarter disk of area 1/2


def _gaussian(p: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.exp(-np.sum(p * p, axis=-1))
    return out


def _product(p: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.prod(p, axis=-1)
    return out


def _disk_triangle(p: np.ndarray) -> np.ndarray:
    inside: np.ndarray = (p[..., 0] ** 2 + p[..., 1] ** 2 < _DISK) & (p[..., 2] < p[..., 3])
    return inside.astype(np.float64)


# name -> (formula, coordinates used (4 or 8), f over points (..., C), exact integral).
INTEGRANDS: dict[str, tuple[str, int, Callable[[np.ndarray], np.ndarray], float]] = {
    "gaussian": ("exp(-(x0^2 + y0^2 + x1^2 + y1^2))", 4, _gaussian, _G**4),
    "product": ("x0 y0 x1 y1", 4, _product, 1.0 / 16.0),
    "disk and x1 < y1": ("[x0^2 + y0^2 < 2/pi] [x1 < y1]", 4, _disk_triangle, 0.25),
    "gaussian 8D": ("exp(-(x0^2 + y0^2 + ... + x3^2 + y3^2)), dimensions=4", 8, _gaussian, _G**8),
}
CHECK_INTEGRANDS = ("gaussian", "product", "disk and x1 < y1")
# scipy Sobol' d=4 over 4096 seeds at N = 4096 (measured over 4096 seeds), and the factor allowed over it.
CHECK_TARGETS = {"gaussian": 1.70e-5, "product": 2.13e-4, "disk and x1 < y1": 5.21e-3}
CHECK_FACTOR = 1.05
CHECK_KURTOSIS = 4.0
CHECK_SEEDS = 4096  # the seeds the targets are figures over

METHODS = {
    "pj-1 padded": "ppj.generate_many(N, seeds, dtype='float64', algorithm='pj-1', dimensions=2 or 4)",
    "pmj02-1 padded": "ppj.generate_many(N, seeds, dtype='float64', algorithm='pmj02-1', dimensions=2 or 4)",
    "sobol-1": "ppj.generate_many(N, seeds, dtype='float64', algorithm='sobol-1', dimensions=2 or 4)",
    "scipy sobol": "scipy.stats.qmc.Sobol(d=4 or 8, scramble=True, seed=s).random_base2(log2 N)",
    "random": "numpy.random.default_rng([s, d]).random((N, d)), d = 4 or 8",
}


def names(ppj: Any) -> list[str]:
    """The methods this ppj can run (sobol-1 only where ppj.ALGORITHMS has it)."""
    algorithms = getattr(ppj, "ALGORITHMS", ())
    out = []
    for name in METHODS:
        algorithm = name.split(" ")[0]
        if algorithm in ("pj-1", "pmj02-1", "sobol-1") and algorithm not in algorithms:
            continue
        out.append(name)
    return out


def available(ppj: Any) -> bool:
    return ppj is not None and "sobol-1" in getattr(ppj, "ALGORITHMS", ())


def points(ppj: Any, name: str, count: int, first: int, seeds: int, coordinates: int) -> np.ndarray:
    """Points (seeds, count, coordinates) as float64."""
    ids = np.arange(first, first + seeds, dtype=np.uint64)
    if name in ("pj-1 padded", "pmj02-1 padded", "sobol-1"):
        algorithm = name.split(" ")[0]
        out = ppj.generate_many(count, ids, dtype="float64", algorithm=algorithm, dimensions=coordinates // 2)
        return np.asarray(out, dtype=np.float64).reshape(seeds, count, coordinates)
    if name == "scipy sobol":
        from scipy.stats import qmc

        m = math.ceil(math.log2(count))
        return np.stack([qmc.Sobol(d=coordinates, scramble=True, seed=int(s)).random_base2(m)[:count] for s in ids])
    if name == "random":
        return np.stack([np.random.default_rng([int(s), coordinates]).random((count, coordinates)) for s in ids])
    raise ValueError(f"unknown point source '{name}'")


def _errors(ppj: Any, name: str, seeds: int, tick: Callable[[], None]) -> dict[str, np.ndarray]:
    """Per integrand: the errors (seeds, levels) of the prefix estimates at 4^k."""
    prefixes = np.array([4**k for k in LEVELS])
    out = {integrand: np.zeros((seeds, len(LEVELS))) for integrand in INTEGRANDS}
    for first in range(FIRST_SEED, FIRST_SEED + seeds, CHUNK):
        size = min(CHUNK, FIRST_SEED + seeds - first)
        row = first - FIRST_SEED
        for coordinates in (4, 8):
            pts = points(ppj, name, MAX_N, first, size, coordinates)
            for integrand, (_, used, f, exact) in INTEGRANDS.items():
                if used != coordinates:
                    continue
                sums = np.cumsum(f(pts), axis=1)[:, prefixes - 1] / prefixes
                out[integrand][row : row + size] = sums - exact
        tick()
    return out


def integration(ppj: Any, seeds: int, tick: Callable[[], None]) -> dict[str, Any]:
    """Relative RMSE (with spread and kurtosis) of every integrand at N = 4^k, per method, and the slopes."""
    powers = [4**k for k in LEVELS]
    methods: dict[str, Any] = {}
    for name in names(ppj):
        errors = _errors(ppj, name, seeds, tick)
        per: dict[str, Any] = {}
        for integrand, (_, _, _, exact) in INTEGRANDS.items():
            at = {str(n): seedstats.summary(errors[integrand][:, i], exact) for i, n in enumerate(powers)}
            rel = [at[str(n)]["relative_rmse"] for n in powers]
            per[integrand] = {"at_powers": at, "slope_4^1..4^7": seedstats.slope(powers, rel)}
        methods[name] = per
    return {
        "seeds": seeds,
        "first_seed": FIRST_SEED,
        "sets": seedstats.SETS,
        "powers": powers,
        "integrands": {name: formula for name, (formula, _, _, _) in INTEGRANDS.items()},
        "what": METHODS,
        "methods": methods,
    }


def steps(ppj: Any, seeds: int) -> int:
    """Progress steps of integration."""
    return len(names(ppj)) * math.ceil(seeds / CHUNK) if available(ppj) else 0


def _check_errors(make: Callable[[int], np.ndarray], seeds: int, count: int) -> dict[str, np.ndarray]:
    errors = {integrand: np.zeros(seeds) for integrand in CHECK_INTEGRANDS}
    for s in range(seeds):
        pts = make(s)
        for integrand in CHECK_INTEGRANDS:
            _, _, f, exact = INTEGRANDS[integrand]
            errors[integrand][s] = float(np.mean(f(pts))) - exact
    return errors


def sobol1_check(ppj: Any, seeds: int = CHECK_SEEDS, count: int = 4096, with_scipy: bool = True) -> dict[str, Any]:
    """The acceptance figures: sobol-1 (float32, as ppj.generate gives by default) over seeds 0..seeds-1 at N =
    count, relative RMSE, spread over independent sets and kurtosis per integrand, against the targets."""

    def sobol1(s: int) -> np.ndarray:
        out = ppj.generate(count, s, algorithm="sobol-1", dimensions=2)
        return np.asarray(out, dtype=np.float64).reshape(count, 4)

    measured = {"sobol-1": _check_errors(sobol1, seeds, count)}
    if with_scipy:
        from scipy.stats import qmc

        m = math.ceil(math.log2(count))
        measured["scipy sobol d=4"] = _check_errors(
            lambda s: qmc.Sobol(d=4, scramble=True, seed=s).random_base2(m)[:count], seeds, count
        )
    sets = 4 if seeds >= 16 else 1
    stats = {
        name: {i: seedstats.summary(e[i], INTEGRANDS[i][3], sets) for i in CHECK_INTEGRANDS}
        for name, e in measured.items()
    }
    rows = []
    for integrand in CHECK_INTEGRANDS:
        mine = stats["sobol-1"][integrand]
        limit = CHECK_FACTOR * CHECK_TARGETS[integrand]
        rows.append(
            {
                "integrand": integrand,
                "relative_rmse": mine["relative_rmse"],
                "limit": limit,
                "kurtosis": mine["kurtosis"],
                # The targets are figures over 4096 seeds: fewer seeds (--quick) give the figures, not a verdict.
                "met": (mine["relative_rmse"] <= limit and mine["kurtosis"] < CHECK_KURTOSIS)
                if seeds >= CHECK_SEEDS
                else None,
            }
        )
    return {
        "call": f"ppj.generate({count}, s, algorithm='sobol-1', dimensions=2) for s in 0..{seeds - 1}",
        "seeds": seeds,
        "count": count,
        "stats": stats,
        "checks": rows,
        "met": all(r["met"] for r in rows) if seeds >= CHECK_SEEDS else None,
    }


def _summary_rows(result: dict[str, Any], integrand: str, n: str) -> list[list[str]]:
    methods = result["methods"]
    best = methods.get("sobol-1", {}).get(integrand, {}).get("at_powers", {}).get(n)
    rows = []
    for name, per in methods.items():
        stats = per[integrand]["at_powers"][n]
        ratio = f"{stats['relative_rmse'] / best['relative_rmse']:.2f}x" if best else "-"
        rows.append([name, seedstats.cell(stats), ratio, f"{per[integrand]['slope_4^1..4^7']:.2f}"])
    return rows


def markdown(result: dict[str, Any], table: Callable[[list[str], list[list[str]]], str]) -> list[str]:
    """The section of the accuracy report: per integrand the figures at 4096, then every N."""
    methods = list(result["methods"])
    out = [
        f"## Four-dimensional domains: integrands coupling two pairs (relative RMSE over {result['seeds']} seeds)",
        "",
        f"Each cell: relative RMSE over all seeds (the least and the largest over {result['sets']} independent sets "
        "of seeds, in the same power of ten) and the error's kurtosis (k; 3 for Gaussian errors). 4D: "
        "`dimensions=2` (x0, y0, x1, y1), scipy d=4; 8D: `dimensions=4`, scipy d=8.",
        "",
    ]
    for integrand, formula in result["integrands"].items():
        out += [
            f"### {integrand}: {formula}",
            "",
            table(["method", "N = 4096", "/ sobol-1", "slope 4^1..4^7"], _summary_rows(result, integrand, "4096")),
            "",
        ]
        body = [
            [str(n)] + [seedstats.cell(result["methods"][m][integrand]["at_powers"][str(n)]) for m in methods]
            for n in result["powers"]
        ]
        out += [table(["N", *methods], body), ""]
    out += [f"- `{name}`: {what}" for name, what in result["what"].items() if name in methods]
    out.append("")
    return out


def check_markdown(check: dict[str, Any], table: Callable[[list[str], list[list[str]]], str]) -> list[str]:
    """The acceptance section: sobol-1 over 4096 seeds against the targets, scipy d=4 beside."""
    body = []
    for row in check["checks"]:
        integrand = row["integrand"]
        cells = [integrand, seedstats.cell(check["stats"]["sobol-1"][integrand])]
        if "scipy sobol d=4" in check["stats"]:
            cells.append(seedstats.cell(check["stats"]["scipy sobol d=4"][integrand]))
        verdict = f"- ({CHECK_SEEDS} seeds needed)" if row["met"] is None else "yes" if row["met"] else "no"
        cells += [f"<= {row['limit']:.2e}, k < {CHECK_KURTOSIS:g}", verdict]
        body.append(cells)
    header = ["integrand", "sobol-1"] + (["scipy sobol d=4"] if "scipy sobol d=4" in check["stats"] else [])
    sets = check["stats"]["sobol-1"][CHECK_INTEGRANDS[0]]["sets"]
    return [
        f"## sobol-1 acceptance check: {check['call']}, N = {check['count']}",
        "",
        f"Relative RMSE over {check['seeds']} seeds (least and largest over {sets} sets of "
        f"{check['seeds'] // sets}), kurtosis k. Target: at most {CHECK_FACTOR}x scipy d=4's figures over 4096 seeds "
        f"({', '.join(f'{v:.2e}' for v in CHECK_TARGETS.values())}) with kurtosis below {CHECK_KURTOSIS:g}.",
        "",
        table([*header, "target", "met"], body),
        "",
    ]


STYLE = {
    "pj-1 padded": ("tab:blue", "o", "-"),
    "pmj02-1 padded": ("tab:green", "s", "-"),
    "sobol-1": ("tab:red", "D", "-"),
    "scipy sobol": ("tab:purple", "P", "--"),
    "random": ("tab:gray", "x", "-"),
}


def file_stem(integrand: str) -> str:
    """The integrand's part of its plot's file name: 'disk and x1 < y1' -> 'disk-and-x1-lt-y1'."""
    return integrand.replace(" ", "-").replace("<", "lt")


def plot(result: dict[str, Any], directory: Path) -> list[Path]:
    """One convergence plot per integrand: relative RMSE against N, the spread over the sets as a band."""
    from ppj_bench import plots

    written = []
    powers = result["powers"]
    for integrand, formula in result["integrands"].items():
        figure = plots.figure(6.4, 4.6, 90)
        ax = figure.subplots()
        for name, per in result["methods"].items():
            color, marker, style = STYLE.get(name, ("k", ".", "-"))
            at = [per[integrand]["at_powers"][str(n)] for n in powers]
            ax.plot(powers, [s["relative_rmse"] for s in at], color=color, marker=marker, ls=style, ms=4, label=name)
            ax.fill_between(powers, [s["spread"][0] for s in at], [s["spread"][1] for s in at], color=color, alpha=0.2)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N (samples)")
        ax.set_ylabel(f"relative RMSE over {result['seeds']} seeds")
        ax.set_title(f"{integrand}: {formula}", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
        figure.tight_layout()
        path = directory / f"accuracy-4d-{file_stem(integrand)}.png"
        figure.savefig(path)
        written.append(path)
    return written


# ---- the hooks of the accuracy run (accuracy.py) and the check mode ----------------------------------------

QUICK_CHECK_SEEDS = 64  # --quick: the check's method on fewer seeds (its targets are for 4096)


def plots_of(result: dict[str, Any], directory: Path) -> list[Path]:
    return plot(result["domains"], directory) if result.get("domains") else []


def run_check(args: Any, command: str) -> int:
    """``ppj bench --sobol1-check``: the acceptance check alone, its table printed and written (JSON, Markdown)."""
    from ppj_bench import machine, report
    from ppj_bench.common import import_ppj, results_dir, write_json

    ppj = import_ppj()
    if not available(ppj):
        print("ppj bench --sobol1-check: needs a ppj with the sobol-1 algorithm", file=sys.stderr)
        return 1
    info = machine.describe(ppj)
    label = args.machine or machine.label(info)
    check = sobol1_check(ppj, seeds=QUICK_CHECK_SEEDS if args.quick else CHECK_SEEDS)
    result = {"benchmark": "ppj bench --sobol1-check", "label": label, "command": command, "machine": info}
    result["sobol1_check"] = check
    directory = results_dir(args.out_dir)
    lines = [f"# {command}: {label}", "", report.environment(result), "", *check_markdown(check, report.table)]
    text = "\n".join(lines)
    json_path, md_path = directory / f"{label}-sobol1-check.json", directory / f"{label}-sobol1-check.md"
    write_json(json_path, result)
    md_path.write_text(text + "\n", encoding="utf-8")
    if args.json:
        write_json(Path(args.json), result)
    print(text)
    print(f"wrote {json_path}\nwrote {md_path}")
    return 3 if check["met"] is False else 0
