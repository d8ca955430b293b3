"""Frames (``ppj_bench.frames``: a frame's error image against one seed per pixel) as a study of the run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ppj_bench import frames, frames_report, report
from ppj_bench.accuracy.study import Context, Study


def _run(context: Context) -> dict[str, Any] | None:
    if not frames.available(context.ppj):
        return None
    result = frames.run(context.ppj, context.quick, context.tick)
    context.scratch["frame_pictures"] = result.pop("_pictures")  # arrays for the plot, not for the JSON
    return result


def _plots(context: Context, directory: Path) -> list[Path]:
    pictures = context.scratch.get("frame_pictures")
    if not pictures or not context.result.get("frames"):
        return []
    return frames_report.plot(context.result["frames"] | {"_pictures": pictures}, directory)


STUDY = Study(
    key="frames",
    phase="frames",
    steps=lambda c: frames.steps(c.ppj, c.quick),
    run=_run,
    section=lambda value: frames_report.markdown(value, report.table),
    plots=_plots,
    images=("![frames: error images and spectra](accuracy-frames.png)",),
)
