"""The discrepancy: L2-star (scipy.stats.qmc.discrepancy) at powers of 4 and at the prefixes between them
(2 * 4^k, 3 * 4^k, odd counts), where plain jittered sampling, taken in its cell order, has no good prefixes."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import plots, report
from ppj_bench.accuracy.sources import FIRST_SEED, Sources, jittered
from ppj_bench.accuracy.study import Context, Study, one_plot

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


def section(disc: dict[str, Any]) -> list[str]:
    names = list(disc["methods"])
    body = [
        [str(n) + (" (4^k)" if 4 ** round(math.log(n, 4)) == n else "")]
        + [f"{disc['methods'][m][str(n)]:.3e}" for m in names]
        for n in disc["counts"]
    ]
    return [
        f"## L2-star discrepancy of the first N samples (mean of {disc['seeds']} seeds)",
        "",
        f"`jittered-prefix`: {disc['jittered-prefix']}.",
        "",
        report.table(["N", *names], body),
        "",
    ]


def _seeds(context: Context) -> int:
    return 8 if context.quick else 32


STUDY = Study(
    key="discrepancy",
    phase="discrepancy",
    steps=lambda c: (len([n for n in c.sources.names() if not n.endswith("-f32")]) + 1) * _seeds(c),
    run=lambda c: discrepancy(c.sources, _seeds(c), c.tick),
    section=section,
    plots=one_plot("accuracy-discrepancy.png", lambda result, path: plot_discrepancy(result["discrepancy"], path)),
    images=("![discrepancy of every prefix](accuracy-discrepancy.png)",),
)
