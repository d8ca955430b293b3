"""The point sets of ``ppj bench --accuracy``: pj-1, pmj02-1 and sobol-1 from the package (checked stratified / a net
before any figure is computed), the published loop from the core program, numpy random, scrambled Sobol and plain
jittered sampling."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ppj_bench import core

LEVELS = list(range(1, 9))  # N = 4^1 .. 4^8
MAX_N = 4 ** LEVELS[-1]
CHUNK = 32  # seeds per block (bounded memory)
FIRST_SEED = 1

METHOD_LABELS = {
    "pj-1": "pj-1 (ppj, float64)",
    "pj-1-f32": "pj-1 (ppj, float32)",
    "pmj02-1": "pmj02-1 (ppj, float64)",
    "pmj02-1-f32": "pmj02-1 (ppj, float32)",
    "sobol-1": "sobol-1 (ppj, float64; without dimensions it is pmj02-1)",
    "paper-cpu-pj": "PJ loop, double + drand48 (paper baseline)",
    "random": "numpy random (float64)",
    "random-f32": "numpy random (float32)",
    "jittered": "plain jittered (new set per N)",
    "sobol": "scrambled Sobol (scipy)",
}


def jittered(n_side: int, rng: np.random.Generator) -> np.ndarray:
    """One sample in each cell of the n x n grid, cells in scanline order (row by row)."""
    j, i = np.divmod(np.arange(n_side * n_side), n_side)
    u = rng.random((n_side * n_side, 2))
    return np.stack([(i + u[:, 0]) / n_side, (j + u[:, 1]) / n_side], axis=1)


def sobol(count: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    m = max(0, math.ceil(math.log2(max(count, 1))))
    return qmc.Sobol(d=2, scramble=True, seed=seed).random_base2(m)[:count]


class Sources:
    """Progressive point sets of `count` samples for blocks of seeds: (seeds, count, 2) float64."""

    def __init__(self, ppj: Any, binary: Path | None) -> None:
        self.ppj = ppj
        self.binary = binary

    def names(self) -> list[str]:
        names = []
        if self.ppj is not None:
            names += ["pj-1", "pj-1-f32"]
            if "pmj02-1" in getattr(self.ppj, "ALGORITHMS", ()):
                names += ["pmj02-1", "pmj02-1-f32"]
            if "sobol-1" in getattr(self.ppj, "ALGORITHMS", ()):
                names.append("sobol-1")
        if self.binary is not None:
            names.append("paper-cpu-pj")
        return [*names, "random", "random-f32", "sobol"]

    def block(self, name: str, count: int, first: int, seeds: int) -> np.ndarray:
        ids = range(first, first + seeds)
        if name in ("pj-1", "pj-1-f32"):
            dtype = "float64" if name == "pj-1" else "float32"
            out = self.ppj.generate_many(count, np.arange(first, first + seeds, dtype=np.uint64), dtype=dtype)
            points = np.asarray(out, dtype=np.float64)
            check_stratified(points, f"ppj.generate_many({count}, seeds {first}..{first + seeds - 1}, {dtype})")
            return points
        if name in ("pmj02-1", "pmj02-1-f32", "sobol-1"):
            dtype = "float32" if name == "pmj02-1-f32" else "float64"
            algorithm = "sobol-1" if name == "sobol-1" else "pmj02-1"
            out = self.ppj.generate_many(
                count, np.arange(first, first + seeds, dtype=np.uint64), dtype=dtype, algorithm=algorithm
            )
            points = np.asarray(out, dtype=np.float64)
            check_net(points, f"ppj.generate_many({count}, seeds {first}..{first + seeds - 1}, {dtype}, {algorithm})")
            return points
        if name == "paper-cpu-pj":
            if self.binary is None:  # names() lists it only with the program
                raise core.CoreBenchError("the paper-cpu-pj points need the ppj_core_bench program")
            return core.points(self.binary, "paper-cpu-pj", count, first, seeds)
        if name == "random":
            return np.stack([np.random.default_rng(s).random((count, 2)) for s in ids])
        if name == "random-f32":
            return np.stack(
                [np.random.default_rng(s).random((count, 2), dtype=np.float32).astype(np.float64) for s in ids]
            )
        if name == "sobol":
            return np.stack([sobol(count, s) for s in ids])
        raise ValueError(f"unknown point source '{name}'")


class NotStratifiedError(AssertionError):
    """pj-1 output that breaks the sequence's defining property: the build under test is wrong."""


def check_stratified(points: np.ndarray, what: str) -> None:
    """Every prefix 4^k of every set holds one sample in each cell of the 2^k grid (pj-1's property).

    The error figures of a broken build would be meaningless, so they are not computed at all."""
    count = points.shape[1]
    k = 0
    while 4 ** (k + 1) <= count:
        k += 1
    for level in sorted({k, max(0, k - 1), min(k, 4)}):
        n = 4**level
        side = 2**level
        cells = np.floor(points[:, :n, 0] * side).astype(np.int64) * side + np.floor(points[:, :n, 1] * side).astype(
            np.int64
        )
        for row, c in enumerate(cells):
            if not np.array_equal(np.sort(c), np.arange(n)):
                raise NotStratifiedError(
                    f"{what}: set {row} is not stratified at its prefix 4^{level}; the ppj build under test is "
                    "broken, so no error figures are computed"
                )


def check_net(points: np.ndarray, what: str) -> None:
    """The largest power-of-two prefix 2^m (m <= 16) of every set is a (0,m,2)-net: each elementary
    interval of every shape 2^a x 2^(m-a) holds one sample (pmj02-1's property)."""
    m = min(16, int(math.log2(points.shape[1])))
    n = 2**m
    for a in range(m + 1):
        cells = np.floor(points[:, :n, 0] * 2**a).astype(np.int64) * 2 ** (m - a) + np.floor(
            points[:, :n, 1] * 2 ** (m - a)
        ).astype(np.int64)
        for row, c in enumerate(cells):
            if not np.array_equal(np.sort(c), np.arange(n)):
                raise NotStratifiedError(
                    f"{what}: set {row} is not a net at its prefix 2^{m} (intervals 2^{a} x 2^{m - a}); the ppj "
                    "build under test is broken, so no error figures are computed"
                )
