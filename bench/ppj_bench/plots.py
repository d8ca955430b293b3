"""PNG plots (matplotlib, small files): the one style of every method, the figures, the speed plots."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ppj_bench import paper, report

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# Colour and marker of every method, speed and accuracy runs alike: a method looks the same in every plot.
STYLE: dict[str, tuple[str, str]] = {
    # The core benchmark's methods.
    "paper-cpu-pj": ("tab:red", "s"),
    "cpu-reference": ("tab:orange", "s"),
    "cpu": ("tab:blue", "D"),
    "cpu-1t": ("lightsteelblue", "D"),
    "cpu-index": ("tab:cyan", "d"),
    "vulkan-level": ("tab:green", "^"),
    "vulkan-index": ("tab:olive", "v"),
    "inline-pj1": ("goldenrod", "<"),
    "inline-pmj02": ("teal", ">"),
    "memset": ("black", "x"),
    "memset-4k": ("gray", "x"),
    "memset-nt": ("dimgray", "+"),
    "cpu-reference-pmj02": ("yellowgreen", "s"),
    "cpu-pmj02": ("forestgreen", "D"),
    "vulkan-pmj02": ("lime", "^"),
    "cpu-d4": ("tab:blue", "1"),
    "cpu-pmj02-d4": ("forestgreen", "2"),
    # The Python peers of the speed run.
    "sobol-f64": ("tab:purple", "P"),
    "numpy-f32": ("tab:brown", "*"),
    "numpy-f64": ("tab:pink", "*"),
    "ppj-auto-f32": ("navy", "."),
    "ppj-cpu-f32": ("slateblue", "."),
    "ppj-vulkan-f32": ("darkgreen", "."),
    "ppj-cpu-f64": ("steelblue", "."),
    "ppj-cpu-pmj02-f32": ("forestgreen", "."),
    "ppj-cpu-f32-out": ("slateblue", "|"),
    "ppj-cpu-pmj02-f32-out": ("forestgreen", "|"),
    # The point sets of the accuracy run.
    "pj-1": ("tab:blue", "o"),
    "pj-1-f32": ("tab:cyan", "."),
    "pmj02-1": ("tab:green", "v"),
    "pmj02-1-f32": ("yellowgreen", "."),
    "random": ("tab:gray", "x"),
    "random-f32": ("silver", "+"),
    "jittered": ("tab:orange", "^"),
    "jittered-prefix": ("tab:orange", "^"),
    "sobol": ("tab:purple", "D"),
    "sobol-1": ("tab:red", "P"),
}


def style(method: str) -> tuple[str, str]:
    """(colour, marker) of `method`; black dots for one not in STYLE."""
    return STYLE.get(method, ("k", "."))


def figure(width: float, height: float, dpi: int) -> Figure:
    """A new figure, without pyplot's global state (nothing to close; PNG through Agg)."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=dpi)


def _series(rows: list[dict[str, Any]], method: str, key: str = "median_ms") -> tuple[list[int], list[float]]:
    pts = sorted((r["count"], r[key]) for r in rows if r.get("method") == method and key in r)
    return [p[0] for p in pts], [p[1] for p in pts]


def _plot_methods(
    axes: Any, rows: list[dict[str, Any]], methods: Any, kind: str, origin: str, line: dict[str, Any]
) -> None:
    """One line per method of `rows` that has figures: ms against count, or ns per sample (kind ns-per-sample)."""
    for method in methods:
        color, marker = style(method)
        xs, ys = _series(rows, method)
        if not xs:
            continue
        if kind == "ns-per-sample":
            ys = [y * 1e6 / x for x, y in zip(xs, ys, strict=False)]
        axes.plot(xs, ys, color=color, marker=marker, label=f"{origin}: {method}", **line)


def speed_plots(result: dict[str, Any], directory: Path, stem: str) -> list[Path]:
    core_rows = result["core"]["results"] if result.get("core") else []
    peers = result.get("peers", [])
    dtype = result["core"]["dtype"] if result.get("core") else "float32"
    title_machine = f"{result['machine']['cpu']} ({result['machine']['cpu_count']} CPUs)"
    written: list[Path] = []
    for kind in ("time", "ns-per-sample"):
        fig = figure(11, 5.6, 100)
        axes = fig.subplots()
        core_methods = [*report.CORE_ORDER, *(m for m in report.PMJ02_ORDER if m not in report.CORE_ORDER)]
        _plot_methods(axes, core_rows, core_methods, kind, "core", {"ms": 4, "lw": 1.6})
        _plot_methods(axes, peers, report.PEER_ORDER, kind, "python", {"ms": 5, "lw": 1.0, "ls": "--"})
        xs = [row[0] for row in paper.TABLE1]
        for column, label, color in ((1, paper.CPU_LABEL, "0.35"), (2, paper.GPU_LABEL, "0.6")):
            ys = [row[column] for row in paper.TABLE1]
            if kind == "ns-per-sample":
                ys = [y * 1e6 / x for x, y in zip(xs, ys, strict=False)]
            axes.plot(xs, ys, color=color, ls=":", lw=2.0, marker="o", mfc="none", ms=5, label=label)
        axes.set_xscale("log")
        axes.set_yscale("log")
        axes.set_xlabel("samples")
        if kind == "time":
            axes.set_ylabel("time to generate (ms, median)")
            axes.set_title(f"generation time ({dtype} output; pj-1 unless named), {title_machine}", fontsize=10)
        else:
            axes.set_ylabel("ns per sample (median)")
            axes.set_title(f"time per sample ({dtype} output), {title_machine}", fontsize=10)
        axes.grid(True, which="major", alpha=0.3)
        axes.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
        fig.tight_layout()
        path = directory / f"{stem}-{kind}.png"
        fig.savefig(path)
        written.append(path)
    return written
