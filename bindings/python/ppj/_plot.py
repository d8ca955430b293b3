"""The picture of ``ppj plot``: the samples in the unit square, titled, with 0-1 ticks.

Dots are sized to the count (about an eighth of the square is ink at any count, and where they would cover more they
turn translucent, so a million samples are an even grey, not a black square). With ``levels`` each prefix level has
its own colour: sample 0, samples 1-3, 4-15, ..., 4^(k-1)..4^k - 1; the first 4^k samples are one per cell of the
2^k x 2^k grid, which is what the colours show. Needs matplotlib (the ``plot`` extra).
"""

from __future__ import annotations

import math
from typing import Any

# Level 0 (sample 0) black, then matplotlib's tab10 in order: eleven levels cover 4^10 = 2^20 samples.
LEVEL_COLOURS = (
    "#000000",
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)
GRID_COLOUR = "0.75"
DPI = 100


def level_of(index: int) -> int:
    """The prefix level of sample ``index``: 0 for sample 0, k for 4^(k-1) <= index < 4^k."""
    return 0 if index == 0 else (index.bit_length() + 1) // 2


def level_bounds(offset: int, count: int) -> list[tuple[int, int, int]]:
    """(level, first, last) of the samples offset..offset + count - 1, by level."""
    out = []
    index, end = offset, offset + count
    while index < end:
        level = level_of(index)
        last = min(end, 4**level) - 1
        out.append((level, index, last))
        index = last + 1
    return out


def _dot(axes_px: float, per_side: float) -> tuple[float, float]:
    """Marker diameter (pixels) and alpha for dots `per_side` to a side of an `axes_px` wide square."""
    diameter = min(12.0, max(0.8, 0.4 * axes_px / per_side))
    ink = per_side**2 * math.pi / 4 * diameter**2 / axes_px**2  # the square's share the dots cover
    return diameter, min(1.0, 0.4 / ink)


def _square(figure: Any, title: str, font: float) -> Any:
    """The unit square's axes: title, ticks at quarters, labels."""
    axes = figure.add_subplot()
    axes.set_title(title, fontsize=font)
    axes.set_xlim(0, 1)
    axes.set_ylim(0, 1)
    axes.set_aspect("equal")
    ticks = [0, 0.25, 0.5, 0.75, 1]
    axes.set_xticks(ticks, ["0", "0.25", "0.5", "0.75", "1"], fontsize=font * 0.8)
    axes.set_yticks(ticks, ["0", "0.25", "0.5", "0.75", "1"], fontsize=font * 0.8)
    axes.set_xlabel("x", fontsize=font * 0.8, labelpad=1)
    axes.set_ylabel("y", fontsize=font * 0.8, labelpad=1)
    axes.tick_params(length=font * 0.25, pad=1)
    return axes


def _grid(axes: Any, grid: int, levels: bool) -> None:
    """The 2^grid x 2^grid grid, each line in the colour of the level whose grid it first belongs to (grey without
    levels)."""
    for level in range(1, grid + 1):
        cells = 1 << level
        lines = [i / cells for i in range(1, cells, 2)]
        colour = LEVEL_COLOURS[level % len(LEVEL_COLOURS)] if levels else GRID_COLOUR
        width = max(0.3, min(0.8, 40 / (1 << grid))) * (1 + 0.5 * (grid - level) if levels else 1)
        alpha = 0.45 if levels else 1.0
        axes.vlines(lines, 0, 1, colors=colour, linewidths=width, alpha=alpha, zorder=1)
        axes.hlines(lines, 0, 1, colors=colour, linewidths=width, alpha=alpha, zorder=1)


def _levels(figure: Any, axes: Any, samples: Any, offset: int, axes_px: float, font: float) -> None:
    """The samples in one colour per prefix level, finest first (the coarser levels' larger dots on top), and the
    legend of the levels under the square."""
    points_per_px = 72 / DPI
    base, base_alpha = _dot(axes_px, math.sqrt(len(samples)))
    bounds = level_bounds(offset, len(samples))
    finest = bounds[-1][0]
    largest = 0.0  # the largest marker drawn, points
    for level, first, last in reversed(bounds):
        diameter = base * min(2.0, 1 + 0.25 * (finest - level))
        rows = samples[first - offset : last - offset + 1]
        label = f"{first}" if first == last else f"{first}-{last}"
        largest = max(largest, diameter * points_per_px)
        axes.plot(
            rows[:, 0],
            rows[:, 1],
            ls="",
            marker="o",
            ms=diameter * points_per_px,
            mew=0,
            color=LEVEL_COLOURS[level % len(LEVEL_COLOURS)],
            alpha=max(base_alpha, 0.5) if level else 1.0,
            zorder=2 + 20 - level,
            label=label,
        )
    handles, labels = axes.get_legend_handles_labels()
    columns = len(labels) if len(labels) <= 7 else (len(labels) + 1) // 2
    figure.legend(
        handles[::-1],
        labels[::-1],
        loc="outside lower center",
        ncols=columns,
        fontsize=font * 0.75,
        frameon=False,
        markerscale=max(0.5, min(1.0, 8 / largest)),
        handletextpad=0.2,
        columnspacing=0.9,
        title="samples, by prefix level",
        title_fontsize=font * 0.75,
    )


def draw(
    samples: Any,
    path: str,
    *,
    title: str,
    offset: int = 0,
    grid: int | None = None,
    levels: bool = False,
    size: int = 800,
) -> None:
    """Writes the PNG `path`, `size` pixels square, of `samples` (an (n, 2) float array of samples offset..)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    font = min(14.0, max(5.0, size / 64))
    figure = Figure(figsize=(size / DPI, size / DPI), dpi=DPI, layout="constrained")
    axes = _square(figure, title, font)
    if grid:
        _grid(axes, grid, levels)
    axes_px = 0.82 * size  # about what the layout leaves the square
    if levels:
        _levels(figure, axes, samples, offset, axes_px, font)
    else:
        diameter, alpha = _dot(axes_px, math.sqrt(len(samples)))
        axes.plot(
            samples[:, 0],
            samples[:, 1],
            ls="",
            marker="o",
            ms=diameter * 72 / DPI,
            mew=0,
            color="black",
            alpha=alpha,
            zorder=2,
        )
    figure.savefig(path, dpi=DPI, metadata={"Title": title, "Software": "ppj plot"})
