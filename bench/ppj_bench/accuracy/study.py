"""What every study of ``ppj bench --accuracy`` is to the run: a :class:`Study` (its result key, progress phase,
step count, run, report section and plots) and the :class:`Context` the run hands it.

A study module defines ``STUDY = Study(...)``; ``ppj_bench.accuracy.studies`` lists them, in the order they run.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ppj_bench.accuracy.sources import Sources


@dataclass
class Context:
    """The run as a study sees it: the package, the core program, the point sources, the arguments, the results of
    the studies before it (``result``), and ``scratch`` for what a study keeps for its plots but not in the JSON."""

    ppj: Any
    binary: Path | None
    sources: Sources
    args: argparse.Namespace
    label: str
    info: dict[str, Any]
    tick: Callable[[], None]
    result: dict[str, Any] = field(default_factory=dict)
    scratch: dict[str, Any] = field(default_factory=dict)

    @property
    def quick(self) -> bool:
        return bool(self.args.quick)


def _no_section(value: Any) -> list[str]:
    return []


def _no_plots(context: Context, directory: Path) -> list[Path]:
    return []


@dataclass(frozen=True)
class Study:
    """One study: ``run(context)`` gives ``result[key]`` (None: skipped, nothing stored) and calls ``context.tick``
    ``steps(context)`` times; ``section(result[key])`` is its part of the report; ``plots(context, directory)`` writes
    its figures and returns their paths; ``images`` are the report's lines for them (``{stem}``: the run's label)."""

    key: str
    phase: str
    steps: Callable[[Context], int]
    run: Callable[[Context], Any]
    section: Callable[[Any], list[str]] = _no_section
    plots: Callable[[Context, Path], list[Path]] = _no_plots
    images: tuple[str, ...] = ()
    lead: bool = False  # its section comes before the others (the targets)


def one_plot(filename: str, draw: Callable[[Any, Path], None]) -> Callable[[Context, Path], list[Path]]:
    """The plots of a study that draws one figure into `filename` of the folder: `draw(the run's result, path)`."""

    def plots(context: Context, directory: Path) -> list[Path]:
        path = directory / filename
        draw(context.result, path)
        return [path]

    return plots


def fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3g}"
