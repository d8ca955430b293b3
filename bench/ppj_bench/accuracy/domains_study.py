"""Four-dimensional domains (``ppj_bench.accuracy_4d``: integrands that couple two pairs, and two domains) and the
sobol-1 acceptance check, as two studies of the run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ppj_bench import accuracy_4d, report
from ppj_bench.accuracy.study import Context, Study


def _domains(context: Context) -> dict[str, Any] | None:
    if not accuracy_4d.available(context.ppj):
        return None
    return accuracy_4d.integration(context.ppj, context.args.seeds, context.tick)


def _check(context: Context) -> dict[str, Any] | None:
    if not accuracy_4d.available(context.ppj):
        return None
    seeds = accuracy_4d.QUICK_CHECK_SEEDS if context.quick else accuracy_4d.CHECK_SEEDS
    return accuracy_4d.sobol1_check(context.ppj, seeds=seeds)


def _plots(context: Context, directory: Path) -> list[Path]:
    return accuracy_4d.plots_of(context.result, directory)


DOMAINS = Study(
    key="domains",
    phase="four-dimensional domains",
    steps=lambda c: accuracy_4d.steps(c.ppj, c.args.seeds),
    run=_domains,
    section=lambda value: accuracy_4d.markdown(value, report.table),
    plots=_plots,
    images=tuple(f"![{name}](accuracy-4d-{accuracy_4d.file_stem(name)}.png)" for name in accuracy_4d.INTEGRANDS),
)

CHECK = Study(
    key="sobol1_check",
    phase="sobol-1 check",
    steps=lambda c: 0,
    run=_check,
    section=lambda value: accuracy_4d.check_markdown(value, report.table),
)
