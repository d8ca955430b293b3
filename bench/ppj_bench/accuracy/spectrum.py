"""The pictures: 256 samples of pj-1 and pmj02-1 beside the published loop's with the 16 x 16 grid, and the radially
averaged power spectrum of pj-1 and pmj02-1 against random (and the others)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import core, plots
from ppj_bench.accuracy.sources import FIRST_SEED, Sources, jittered
from ppj_bench.accuracy.study import Context, Study


def power_spectrum(points: np.ndarray, k_max: int) -> np.ndarray:
    """Mean periodogram |sum_j exp(-2 pi i k . x_j)|^2 / N over the sets, k in [-k_max, k_max]^2."""
    k = np.arange(-k_max, k_max + 1)
    total = np.zeros((len(k), len(k)))
    for pts in points:
        ex = np.exp(-2j * np.pi * np.outer(k, pts[:, 0]))
        ey = np.exp(-2j * np.pi * np.outer(k, pts[:, 1]))
        total += np.abs(ex @ ey.T) ** 2 / len(pts)
    return total / len(points)


def radial(spectrum: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k_max = spectrum.shape[0] // 2
    k = np.arange(-k_max, k_max + 1)
    r = np.sqrt(k[:, None] ** 2 + k[None, :] ** 2)
    bins = np.rint(r).astype(int)
    mask = (bins > 0) & (bins <= k_max)
    sums = np.bincount(bins[mask], weights=spectrum[mask], minlength=k_max + 1)
    counts = np.bincount(bins[mask], minlength=k_max + 1)
    radii = np.arange(1, k_max + 1)
    return radii, sums[1:] / np.maximum(counts[1:], 1)


def spectra(sources: Sources, count: int, seeds: int, tick: Callable[[], None]) -> dict[str, Any]:
    k_max = 2 * math.isqrt(count)
    out: dict[str, Any] = {"count": count, "seeds": seeds, "k_max": k_max, "methods": {}}
    names = [n for n in sources.names() if n in ("pj-1", "pmj02-1", "random", "sobol")] + ["jittered"]
    for name in names:
        if name == "jittered":
            pts = np.stack([jittered(math.isqrt(count), np.random.default_rng([s, 7])) for s in range(seeds)])
        else:
            pts = sources.block(name, count, FIRST_SEED, seeds)
        spec = power_spectrum(pts, k_max)
        radii, values = radial(spec)
        out["methods"][name] = {"radius": radii.tolist(), "power": values.tolist(), "_2d": spec}
        tick()
    return out


def plot_points(pj1: np.ndarray, paper: np.ndarray, path: Path, pmj02: np.ndarray | None = None) -> None:
    panels = [(pj1, "pj-1 (ppj), 256 samples, seed 1")]
    if pmj02 is not None:
        panels.append((pmj02, "pmj02-1 (ppj), 256 samples, seed 1"))
    panels.append((paper, "PJ loop, double + drand48, 256 samples, seed 1"))
    figure = plots.figure(4.5 * len(panels), 4.7, 90)
    axes = figure.subplots(1, len(panels))
    for ax, (pts, title) in zip(axes, panels, strict=True):
        for t in range(17):
            width = 0.8 if t % 4 == 0 else 0.3
            ax.axhline(t / 16, color="0.6", lw=width)
            ax.axvline(t / 16, color="0.6", lw=width)
        ax.scatter(pts[:, 0], pts[:, 1], s=7, color="black")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path)


def plot_spectrum(spec: dict[str, Any], path: Path) -> None:
    images = [n for n in ("pj-1", "pmj02-1", "random") if n in spec["methods"]]
    figure = plots.figure(5 * (len(images) + 1), 4.6, 85)
    axes = figure.subplots(1, len(images) + 1)
    k_max = spec["k_max"]
    for ax, name in zip(axes[:-1], images, strict=True):
        image = np.log10(np.maximum(spec["methods"][name]["_2d"], 1e-3))
        shown = ax.imshow(
            image, extent=(-k_max, k_max, -k_max, k_max), origin="lower", cmap="gray", vmin=-1.5, vmax=0.7
        )
        ax.set_title(f"{name}: mean periodogram (log10), {spec['count']} points x {spec['seeds']} sets", fontsize=8)
        ax.set_xlabel("frequency k_x")
        ax.set_ylabel("frequency k_y")
        figure.colorbar(shown, ax=ax, shrink=0.8)
    ax = axes[-1]
    for name, values in spec["methods"].items():
        color, _ = plots.style(name)
        ax.plot(values["radius"], values["power"], color=color, lw=1.4, label=name)
    ax.axhline(1.0, color="0.7", lw=0.8)
    ax.axvline(math.isqrt(spec["count"]), color="0.7", lw=0.8, ls="--")
    ax.set_xlabel("radial frequency |k| (dashed: sqrt(N))")
    ax.set_ylabel("power (random = 1)")
    ax.set_title("radially averaged power spectrum", fontsize=9)
    ax.set_ylim(0, 2.0)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path)


def spectrum(context: Context) -> dict[str, Any]:
    """The spectra for the JSON (radial averages); the 2D periodograms kept in the scratch for the plot."""
    spec = spectra(context.sources, 1024, 16 if context.quick else 64, context.tick)
    context.scratch["spectrum"] = spec
    out = {k: v for k, v in spec.items() if k != "methods"}
    out["methods"] = {name: {"radius": m["radius"], "power": m["power"]} for name, m in spec["methods"].items()}
    return out


def _plots(context: Context, directory: Path) -> list[Path]:
    ppj, binary = context.ppj, context.binary
    pj1 = np.asarray(ppj.generate(256, seed=FIRST_SEED, dtype="float64"))
    pmj02 = (
        np.asarray(ppj.generate(256, seed=FIRST_SEED, dtype="float64", algorithm="pmj02-1"))
        if "pmj02-1" in context.sources.names()
        else None
    )
    paper = core.points(binary, "paper-cpu-pj", 256, FIRST_SEED, 1)[0] if binary else pj1
    plot_points(pj1, paper, directory / "accuracy-points.png", pmj02)
    plot_spectrum(context.scratch["spectrum"], directory / "accuracy-spectrum.png")
    return [directory / "accuracy-points.png", directory / "accuracy-spectrum.png"]


STUDY = Study(
    key="spectrum",
    phase="spectra",
    steps=lambda c: len([n for n in c.sources.names() if n in ("pj-1", "pmj02-1", "random", "sobol")]) + 1,
    run=spectrum,
    plots=_plots,
    images=(
        "![256 samples with the 16x16 grid](accuracy-points.png)",
        "![power spectra](accuracy-spectrum.png)",
    ),
)
