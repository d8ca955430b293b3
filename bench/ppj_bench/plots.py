"""PNG plots of the speed results (matplotlib, Agg backend; small files)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ppj_bench import paper

CORE_STYLE = {
    "paper-cpu-pj": ("tab:red", "o"),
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
}
PEER_STYLE = {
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
}


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _series(rows: list[dict[str, Any]], method: str, key: str = "median_ms") -> tuple[list[int], list[float]]:
    pts = sorted((r["count"], r[key]) for r in rows if r.get("method") == method and key in r)
    return [p[0] for p in pts], [p[1] for p in pts]


def speed_plots(result: dict[str, Any], directory: Path, stem: str) -> list[Path]:
    plt = _pyplot()
    core_rows = result["core"]["results"] if result.get("core") else []
    peers = result.get("peers", [])
    dtype = result["core"]["dtype"] if result.get("core") else "float32"
    title_machine = f"{result['machine']['cpu']} ({result['machine']['cpu_count']} CPUs)"
    written: list[Path] = []
    for kind in ("time", "ns-per-sample"):
        figure, axes = plt.subplots(figsize=(11, 5.6), dpi=100)
        for method, (color, marker) in CORE_STYLE.items():
            xs, ys = _series(core_rows, method)
            if not xs:
                continue
            if kind == "ns-per-sample":
                ys = [y * 1e6 / x for x, y in zip(xs, ys, strict=False)]
            axes.plot(xs, ys, color=color, marker=marker, ms=4, lw=1.6, label=f"core: {method}")
        for method, (color, marker) in PEER_STYLE.items():
            xs, ys = _series(peers, method)
            if not xs:
                continue
            if kind == "ns-per-sample":
                ys = [y * 1e6 / x for x, y in zip(xs, ys, strict=False)]
            axes.plot(xs, ys, color=color, marker=marker, ms=5, lw=1.0, ls="--", label=f"python: {method}")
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
        figure.tight_layout()
        path = directory / f"{stem}-{kind}.png"
        figure.savefig(path)
        plt.close(figure)
        written.append(path)
    return written
