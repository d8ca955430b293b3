"""The frames experiment (frames.py) as Markdown and pictures: tables of LF, peak and RMSE ratio with their
spread over the sets, the maps compared, the targets, and the error images and spectra of each algorithm
beside one seed per pixel."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

PICTURE = "accuracy-frames.png"


def _cell(summary: dict[str, Any], digits: int = 2) -> str:
    if summary["min"] == summary["max"]:
        return f"{summary['mean']:.{digits}f}"
    return f"{summary['mean']:.{digits}f} ({summary['min']:.{digits}f}-{summary['max']:.{digits}f})"


def _table_of(per: dict[str, Any], spps: list[int], table: Callable[[list[str], list[list[str]]], str]) -> str:
    body = []
    for spp in spps:
        s, t = per["smooth"][str(spp)], per["step"][str(spp)]
        body.append(
            [
                str(spp),
                _cell(s["lf"]),
                _cell(t["lf"]),
                _cell(s["peak"], 1),
                _cell(t["peak"], 1),
                f"{s['rmse_ratio_pooled']:.2f}: {_cell(s['rmse_ratio'])}",
                f"{t['rmse_ratio_pooled']:.2f}: {_cell(t['rmse_ratio'])}",
                f"{s['lf_one_seed_per_pixel']['mean']:.2f} / {t['lf_one_seed_per_pixel']['mean']:.2f}",
            ]
        )
    header = ["spp", "LF smooth", "LF step", "peak smooth", "peak step", "RMSE ratio smooth", "RMSE ratio step"]
    return table([*header, "LF one seed per pixel (smooth / step)"], body)


def markdown(result: dict[str, Any], table: Callable[[list[str], list[list[str]]], str]) -> list[str]:
    spps = result["spps"]
    out = [
        f"## Frames: {result['size']} x {result['size']} pixels, the error image's spectrum "
        f"({result['sets']} sets of {result['frames_per_set']} frames)",
        "",
        "LF: the error spectrum's mean power below a quarter of Nyquist over its mean (white noise 1.0); peak: its "
        "largest non-DC bin over its mean; RMSE ratio: per-pixel RMSE of the frame over that of one seed per pixel "
        "(`generate_many`, same algorithm), pooled over every set, then the mean over the sets (their range). "
        "Other cells: the mean over the sets (their range).",
        "",
    ]
    for algorithm, per in result["methods"].items():
        out += [f"### {algorithm} frames", "", _table_of(per, spps, table), ""]
    if result["maps"]:
        out += _maps_markdown(result, table)
    if result.get("targets"):
        rows = [
            [t["what"], t["target"], f"{t['value']:.3f}", f"{t['worst_set']:.3f}", t["met"]] for t in result["targets"]
        ]
        out += [
            "### Frames against their targets",
            "",
            "Measured: LF and peak averaged over the sets, the RMSE ratio pooled over them; the worst single set of "
            f"{result['frames_per_set']} frames beside it.",
            "",
            table(["figure", "target", "measured", "worst set", "met"], rows),
            "",
        ]
    return out


def _maps_markdown(result: dict[str, Any], table: Callable[[list[str], list[list[str]]], str]) -> list[str]:
    spps = result["spps"]
    out: list[str] = []
    out += [
        "### The maps compared, over pmj02-1 (docs/ALGORITHM.md, 'The choice of scramble')",
        "",
        "Means over the sets. Axis ratio: the low-frequency error power along the horizontal axis over that along "
        "the vertical (1.0: isotropic).",
        "",
    ]
    body = []
    for label, per in result["maps"].items():
        lf_s = " / ".join(f"{per['smooth'][str(n)]['lf']['mean']:.2f}" for n in spps)
        lf_t = " / ".join(f"{per['step'][str(n)]['lf']['mean']:.2f}" for n in spps)
        peak = max(per[i][str(n)]["peak"]["mean"] for i in ("smooth", "step") for n in spps)
        axis = " / ".join(f"{per['smooth'][str(n)]['axis_ratio']['mean']:.2f}" for n in spps)
        body.append([label, lf_s, lf_t, f"{peak:.1f}", axis])
    spp_names = " / ".join(str(n) for n in spps)
    out += [
        table(
            [
                "map",
                f"LF smooth ({spp_names} spp)",
                f"LF step ({spp_names} spp)",
                "peak (largest mean)",
                f"axis ratio, smooth ({spp_names} spp)",
            ],
            body,
        ),
        "",
    ]
    return out


def _log_spectrum(power: np.ndarray) -> np.ndarray:
    shifted = np.fft.fftshift(power / power[power > 0].mean())
    shifted[shifted.shape[0] // 2, shifted.shape[1] // 2] = 1.0  # the DC bin (zero: mean removed)
    out: np.ndarray = np.log10(shifted)
    return out


def plot(result: dict[str, Any], directory: Path) -> list[Path]:
    """accuracy-frames.png: per algorithm (and one seed per pixel of the first), the error image and its
    averaged spectrum at 4 spp, smooth and step."""
    from ppj_bench import plots

    pictures = result["_pictures"]
    # sobol-1's pair 0 is pmj02-1, so its frames here are pmj02-1's: one row for both.
    shown = [a for a in pictures if not (a == "sobol-1" and "pmj02-1" in pictures)]
    rows = [
        (f"{a}: frame" + (" (= sobol-1)" if a == "pmj02-1" and "sobol-1" in pictures else ""), a, "_error", "_power")
        for a in shown
    ]
    first = "pmj02-1" if "pmj02-1" in pictures else shown[0]
    rows.append((f"{first}: one seed per pixel", first, "_white_error", "_white_power"))
    figure = plots.figure(12, 2.9 * len(rows), 72)
    axes = figure.subplots(len(rows), 4, squeeze=False)
    for r, (label, algorithm, error_key, power_key) in enumerate(rows):
        for c, integrand in enumerate(("smooth", "step")):
            pic = pictures[algorithm][integrand]
            error = pic[error_key]
            limit = float(np.abs(pictures[first][integrand]["_white_error"]).max())
            ax = axes[r][2 * c]
            ax.imshow(error[:64, :64], cmap="RdBu", vmin=-limit, vmax=limit, interpolation="nearest")
            ax.set_title(f"{label}\n{integrand}: error, 64 x 64 of it (4 spp)", fontsize=8)
            ax = axes[r][2 * c + 1]
            ax.imshow(_log_spectrum(pic[power_key]), cmap="magma", vmin=-1.5, vmax=1.0, extent=(-0.5, 0.5, -0.5, 0.5))
            ax.set_title(f"{integrand}: log10 power / mean, 8 frames", fontsize=8)
        for ax in axes[r]:
            ax.set_xticks([])
            ax.set_yticks([])
    figure.suptitle("Frames: error images and their spectra (blue noise: little power at the centre)")
    figure.tight_layout()
    path = directory / PICTURE
    figure.savefig(path)
    return [path]


def main(argv: list[str] | None = None) -> int:
    """``python -m ppj_bench.frames_report [--quick] [--out-dir DIR]``: the frames experiment of ``ppj bench
    --accuracy`` alone, written as <label>-frames.json and .md and accuracy-frames.png."""
    import argparse

    from ppj_bench import frames, machine, report
    from ppj_bench.common import Progress, import_ppj, results_dir, write_json

    parser = argparse.ArgumentParser(prog="python -m ppj_bench.frames_report", description=main.__doc__)
    parser.add_argument("--quick", action="store_true", help=f"{frames.QUICK_SETS} sets of frames, no map comparison")
    parser.add_argument("--out-dir", metavar="DIR", help="where results go (default: bench/results of the source tree)")
    args = parser.parse_args(argv)
    ppj = import_ppj()
    if ppj is None or not frames.available(ppj):
        print("ppj_bench.frames_report: needs the ppj package with generate_frame")
        return 1
    info = machine.describe(ppj)
    label = machine.label(info)
    directory = results_dir(args.out_dir)
    progress = Progress(True, frames.steps(ppj, args.quick), "frames")
    try:
        result = frames.run(ppj, args.quick, progress.tick)
    finally:
        progress.close()
    written = plot(result, directory)
    result.pop("_pictures")
    result["machine"] = info
    write_json(directory / f"{label}-frames.json", result)
    text = "\n".join(markdown(result, report.table))
    (directory / f"{label}-frames.md").write_text(text + "\n", encoding="utf-8")
    print(text)
    for path in [directory / f"{label}-frames.json", directory / f"{label}-frames.md", *written]:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
