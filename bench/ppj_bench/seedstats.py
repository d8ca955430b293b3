"""The statistics of an error over seeds, the same for every table that shows them.

An estimator's errors e_s = estimate(seed s) - exact value, one per seed (randomisation):

- RMSE: sqrt(mean of e_s^2) over all seeds; relative RMSE: RMSE / |exact value|;
- spread: the least and the largest RMSE over `sets` disjoint sets of consecutive seeds (sizes equal or one
  apart; independent randomisations), so a reader sees how much of a difference between two methods is the seeds';
- kurtosis: mean(e^4) / mean(e^2)^2 about the exact value (the estimators here are unbiased): 3 for Gaussian
  errors, larger when a few seeds give most of the error (heavy tails).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

SETS = 4  # independent sets of seeds for the spread
NOTE = (
    f"Each RMSE with, in parentheses, the least and the largest RMSE over {SETS} independent sets of the seeds (in the "
    "same power of ten), and k: the error's kurtosis mean(e^4) / mean(e^2)^2, 3 for Gaussian errors, large when a few "
    "seeds make most of the error."
)


def summary(errors: np.ndarray, exact: float, sets: int = SETS) -> dict[str, Any]:
    """RMSE, relative RMSE, its spread over `sets` sets of seeds and the kurtosis of `errors` (one per seed)."""
    e = np.asarray(errors, dtype=np.float64)
    if e.ndim != 1 or e.size < sets:
        raise ValueError(f"need at least {sets} seeds, one error each; got shape {e.shape}")
    square = float(np.mean(e * e))
    rmse = math.sqrt(square)
    per_set = [math.sqrt(float(np.mean(part * part))) for part in np.array_split(e, sets)]
    kurtosis = float(np.mean(e**4)) / square**2 if square > 0 else float("nan")
    scale = abs(exact)
    return {
        "rmse": rmse,
        "relative_rmse": rmse / scale,
        "relative_rmse_sets": [r / scale for r in per_set],
        "spread": [min(per_set) / scale, max(per_set) / scale],
        "kurtosis": kurtosis,
        "seeds": int(e.size),
        "sets": sets,
    }


def slope(ns: list[int], errors: list[float]) -> float:
    """The fitted log-log slope of `errors` over `ns`."""
    return float(np.polyfit(np.log(ns), np.log(errors), 1)[0])


def cell(stats: dict[str, Any], absolute: bool = False) -> str:
    """'1.70e-05 (1.60-1.80) k3.1': relative RMSE (or the RMSE itself), its spread over the sets (same exponent),
    kurtosis."""
    scale_of = stats["rmse"] / stats["relative_rmse"] if absolute and stats["relative_rmse"] else 1.0
    value = stats["relative_rmse"] * scale_of
    low, high = (v * scale_of for v in stats["spread"])
    exponent = math.floor(math.log10(value)) if value > 0 else 0
    scale = 10.0**exponent
    return f"{value:.2e} ({low / scale:.2f}-{high / scale:.2f}) k{stats['kurtosis']:.1f}"
