"""``ppj bench``: the speed of a frame (issue 22, item 5).

A 1920 x 1080 frame at 16 spp of pmj02-1 with dimensions=4, float32, into a ready buffer (out=):
``ppj.generate_frame(16, seed, width=1920, height=1080, algorithm='pmj02-1', dimensions=4, out=frame)``
against ``ppj.generate`` of as many samples and pairs into a ready buffer (1920 * 1080 * 16 rows of 4
pairs), on cpu (the target: within 1.5x) and, beside them, on vulkan. Interleaved runs (timing.py),
minimum and median.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ppj_bench import speed, timing

WIDTH, HEIGHT, SPP, DIMENSIONS = 1920, 1080, 16, 4
SEED = 7
TARGET = 1.5
MAX_RUNS = 5  # each call is about a second here (133 M pairs); lavapipe's several


def available(ppj: Any, max_level: int = 11) -> bool:
    """Whether to run it: a ppj with frames, in a run that reaches the large sizes (4^11 and up)."""
    return ppj is not None and hasattr(ppj, "generate_frame") and "pmj02-1" in ppj.ALGORITHMS and max_level >= 11


def runs_of(runs: int) -> int:
    return min(runs, MAX_RUNS)


def run(ppj: Any, runs: int, tick: Callable[[], None], width: int = WIDTH, height: int = HEIGHT) -> dict[str, Any]:
    import numpy as np

    frame = np.empty((height, width, SPP, DIMENSIONS, 2), dtype=np.float32)
    rows = np.empty((width * height * SPP, DIMENSIONS, 2), dtype=np.float32)
    options = {"algorithm": "pmj02-1", "dimensions": DIMENSIONS, "dtype": "float32"}
    backends = ["cpu"] + (["vulkan"] if speed.vulkan_available(ppj) else [])

    def frame_on(backend: str) -> Callable[[], Any]:
        return lambda: ppj.generate_frame(SPP, SEED, width=width, height=height, backend=backend, out=frame, **options)

    def generate_on(backend: str) -> Callable[[], Any]:
        return lambda: ppj.generate(width * height * SPP, SEED, backend=backend, out=rows, **options)

    methods: dict[str, Callable[[], Any]] = {}
    for backend in backends:
        methods[f"frame {backend}"] = frame_on(backend)
        methods[f"generate {backend}"] = generate_on(backend)
    measured = timing.interleaved(methods, runs_of(runs), 0.0, tick)
    # The same bits either way, checked once outside the clock: pixel (x, y) of the frame against its rows.
    index = ppj.generate_frame(SPP, SEED, width=width, height=height, tile=(width - 1, height - 1, 1, 1), **options)
    if not np.array_equal(index[0, 0], frame[height - 1, width - 1]):
        raise AssertionError("generate_frame's tile differs from the crop of the whole frame")
    result: dict[str, Any] = {
        "frame": f"{width} x {height} at {SPP} spp, pmj02-1, dimensions={DIMENSIONS}, float32, out=",
        "pairs": width * height * SPP * DIMENSIONS,
        "methods": measured,
        "target": TARGET,
    }
    for backend in backends:
        f, g = measured[f"frame {backend}"], measured[f"generate {backend}"]
        if "min_ms" in f and "min_ms" in g:
            result[f"ratio_{backend}"] = f["min_ms"] / g["min_ms"]
            result[f"ratio_{backend}_median"] = f["median_ms"] / g["median_ms"]
    return result


def markdown(result: dict[str, Any]) -> str:
    lines = [
        f"## A frame: {result['frame']} ({result['pairs'] / 1e6:.0f} M pairs)",
        "",
        "| method | min ms | median ms | ns per pair (min) |",
        "|---|---|---|---|",
    ]
    for name, m in result["methods"].items():
        if "error" in m:
            lines.append(f"| {name} | {m['error']} | | |")
        else:
            per = m["min_ms"] * 1e6 / result["pairs"]
            lines.append(f"| {name} | {m['min_ms']:.1f} | {m['median_ms']:.1f} | {per:.2f} |")
    lines.append("")
    for backend in ("cpu", "vulkan"):
        if f"ratio_{backend}" in result:
            ratio = result[f"ratio_{backend}"]
            verdict = f" (target <= {result['target']}x: {'met' if ratio <= result['target'] else 'NOT met'})"
            lines.append(
                f"- {backend}: frame / generate of as many samples and pairs = {ratio:.2f}x (min), "
                f"{result[f'ratio_{backend}_median']:.2f}x (median)" + (verdict if backend == "cpu" else "")
            )
    lines.append("")
    return "\n".join(lines)
