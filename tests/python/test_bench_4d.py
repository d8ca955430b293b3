"""The four-dimensional parts of `ppj bench`: the error statistics (seedstats), the integrands' exact values, the
methods' point layouts, the sobol-1 check as a real subprocess, and the 4D speed section of a small speed run."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ppj
from ppj_bench import accuracy_4d, report, seedstats

PPJ = [sys.executable, "-m", "ppj"]


def test_summary_of_known_errors() -> None:
    errors = np.array([1.0, -1.0, 1.0, -1.0, 2.0, -2.0, 2.0, -2.0])
    s = seedstats.summary(errors, exact=0.5, sets=2)
    assert s["rmse"] == pytest.approx(math.sqrt(2.5))
    assert s["relative_rmse"] == pytest.approx(2 * math.sqrt(2.5))
    assert s["spread"] == pytest.approx([2.0, 4.0])  # sets of 4: RMSE 1 and 2, over 0.5
    assert s["kurtosis"] == pytest.approx(np.mean(errors**4) / 2.5**2)
    gaussian = np.random.default_rng(1).standard_normal(400_000)
    assert seedstats.summary(gaussian, 1.0)["kurtosis"] == pytest.approx(3.0, abs=0.05)
    heavy = np.random.default_rng(2).standard_t(5, 400_000)  # kurtosis 9
    assert seedstats.summary(heavy, 1.0)["kurtosis"] > 6
    assert seedstats.summary(np.ones(10), 1.0, sets=4)["spread"] == [1.0, 1.0]  # sets of 3, 3, 2, 2
    with pytest.raises(ValueError, match="at least 4 seeds"):
        seedstats.summary(np.ones(3), 1.0)
    assert seedstats.cell({"relative_rmse": 1.7e-5, "spread": [1.6e-5, 1.8e-5], "kurtosis": 3.14}) == (
        "1.70e-05 (1.60-1.80) k3.1"
    )


def test_exact_values_of_the_integrands() -> None:
    """Each stated integral against a product Gauss-Legendre rule (smooth factors) or its closed form."""
    nodes, weights = np.polynomial.legendre.leggauss(40)
    x, w = (nodes + 1) / 2, weights / 2
    g = float(np.sum(w * np.exp(-x * x)))
    assert accuracy_4d.INTEGRANDS["gaussian"][3] == pytest.approx(g**4, rel=1e-13)
    assert accuracy_4d.INTEGRANDS["gaussian 8D"][3] == pytest.approx(g**8, rel=1e-13)
    assert accuracy_4d.INTEGRANDS["product"][3] == 1 / 16
    # The quarter disk of radius^2 2/pi has area 1/2; x1 < y1 holds on half the square.
    assert math.pi / 4 * accuracy_4d._DISK == pytest.approx(0.5)
    assert accuracy_4d.INTEGRANDS["disk and x1 < y1"][3] == 0.25
    p = np.array([[0.1, 0.2, 0.3, 0.9], [0.9, 0.9, 0.1, 0.9], [0.1, 0.2, 0.9, 0.3]])
    assert accuracy_4d.INTEGRANDS["disk and x1 < y1"][2](p).tolist() == [1.0, 0.0, 0.0]
    assert accuracy_4d.INTEGRANDS["product"][2](p)[0] == pytest.approx(0.1 * 0.2 * 0.3 * 0.9)


def test_points_are_pairs_side_by_side() -> None:
    """ppj's points are generate_many's pairs in order (x0, y0, x1, y1, ...); the peers have the same shape."""
    got = accuracy_4d.points(ppj, "pmj02-1 padded", 64, 3, 2, 8)
    want = ppj.generate_many(64, [3, 4], dtype="float64", algorithm="pmj02-1", dimensions=4)
    assert got.shape == (2, 64, 8) and np.array_equal(got[1, :, 2:4], want[1, :, 1])
    for name in ("scipy sobol", "random"):
        pts = accuracy_4d.points(ppj, name, 64, 3, 2, 4)
        assert pts.shape == (2, 64, 4) and pts.min() >= 0 and pts.max() < 1
    assert accuracy_4d.names(ppj)[-2:] == ["scipy sobol", "random"]
    with pytest.raises(ValueError, match="unknown point source"):
        accuracy_4d.points(ppj, "halton", 4, 0, 1, 4)


def test_the_check_table_says_met_or_not() -> None:
    """The check's verdicts from its own figures: the limit is 1.05x the target and the kurtosis below 4."""
    stats = {"relative_rmse": 1.0e-5, "spread": [0.9e-5, 1.1e-5], "kurtosis": 3.0, "sets": 4}
    check = {
        "call": "c",
        "seeds": 16,
        "count": 4096,
        "stats": {"sobol-1": dict.fromkeys(accuracy_4d.CHECK_INTEGRANDS, stats)},
        "checks": [
            {"integrand": i, "relative_rmse": 1e-5, "limit": 1.05 * accuracy_4d.CHECK_TARGETS[i], "met": True}
            for i in accuracy_4d.CHECK_INTEGRANDS
        ],
    }
    text = "\n".join(accuracy_4d.check_markdown(check, report.table))
    assert "| gaussian | 1.00e-05 (0.90-1.10) k3.0 | <= 1.79e-05, k < 4 | yes |" in text
    check["checks"][1]["met"] = False
    check["checks"][2]["met"] = None  # fewer seeds than the targets' 4096: no verdict
    text = "\n".join(accuracy_4d.check_markdown(check, report.table))
    assert "| product | 1.00e-05 (0.90-1.10) k3.0 | <= 2.24e-04, k < 4 | no |" in text
    assert "| disk and x1 < y1 | 1.00e-05 (0.90-1.10) k3.0 | <= 5.47e-03, k < 4 | - (4096 seeds needed) |" in text


def test_the_sobol1_check_runs_as_a_command(tmp_path: Path, clean_env: dict[str, str]) -> None:
    args = ["bench", "--sobol1-check", "--quick", "--machine", "smoke", "--out-dir", str(tmp_path), "--no-progress"]
    result = subprocess.run([*PPJ, *args], env=clean_env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    document = json.loads((tmp_path / "smoke-sobol1-check.json").read_text())
    check = document["sobol1_check"]
    assert check["seeds"] == accuracy_4d.QUICK_CHECK_SEEDS and check["count"] == 4096
    assert check["met"] is None and all(row["met"] is None for row in check["checks"])  # 64 seeds: no verdict
    # The same figures from the calls the check names, here.
    for integrand in accuracy_4d.CHECK_INTEGRANDS:
        _, _, f, exact = accuracy_4d.INTEGRANDS[integrand]
        errors = [
            float(np.mean(f(ppj.generate(4096, s, algorithm="sobol-1", dimensions=2).reshape(4096, 4).astype(float))))
            - exact
            for s in range(check["seeds"])
        ]
        assert check["stats"]["sobol-1"][integrand]["relative_rmse"] == pytest.approx(
            math.sqrt(np.mean(np.square(errors))) / exact, rel=1e-12
        )
    assert "sobol-1 acceptance check" in result.stdout
