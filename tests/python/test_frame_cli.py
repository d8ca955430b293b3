"""`ppj frame`, run as a real subprocess: every format holds exactly ppj.generate_frame's values, CSV lays out
one line per sample with the pixel and sample columns, and bad arguments are one-line errors."""

from __future__ import annotations

import csv
import io
import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import ppj


@pytest.fixture
def run(ppj_command, clean_env):
    def run(*args: str, check: bool = True) -> subprocess.CompletedProcess[bytes]:
        result = subprocess.run([ppj_command, *args], env=clean_env, capture_output=True, timeout=120)
        if check:
            assert result.returncode == 0, result.stderr.decode()
        return result

    return run


def test_npy_and_bin_are_the_array(run, tmp_path: Path) -> None:
    want = ppj.generate_frame(3, 9, width=7, height=5, tile=(2, 1, 4, 3), dimensions=2, dtype="float64")
    run("frame", "3", "-W", "7", "-H", "5", "--tile", "2", "1", "4", "3", "-s", "9", "-D", "2", "-d", "float64",
        "-o", str(tmp_path / "f.npy"))  # fmt: skip
    assert np.array_equal(np.load(tmp_path / "f.npy"), want)
    run("frame", "3", "-W", "7", "-H", "5", "--tile", "2", "1", "4", "3", "-s", "9", "-D", "2", "-d", "float64",
        "-o", str(tmp_path / "f.bin"))  # fmt: skip
    assert np.array_equal(np.fromfile(tmp_path / "f.bin", dtype="<f8").reshape(want.shape), want)


@pytest.mark.parametrize("algorithm", ["pj-1", "pmj02-1", "sobol-1"])
def test_csv_is_one_line_per_sample(run, algorithm) -> None:
    want = ppj.generate_frame(2, 4, width=5, height=3, tile=(1, 1, 3, 2), dimensions=2, algorithm=algorithm)
    out = run("frame", "2", "-W", "5", "-H", "3", "-t", "1", "1", "3", "2", "-s", "4", "-D", "2", "-a", algorithm)
    rows = list(csv.reader(io.StringIO(out.stdout.decode())))
    assert rows[0] == ["px", "py", "s", "x0", "y0", "x1", "y1"]
    assert len(rows) == 1 + 3 * 2 * 2
    for row in rows[1:]:
        px, py, s = (int(v) for v in row[:3])
        values = np.array([float(v) for v in row[3:]], dtype=np.float32).reshape(2, 2)
        assert np.array_equal(values, want[py - 1, px - 1, s]), row


def test_json_holds_the_request_and_the_array(run, tmp_path: Path) -> None:
    run("frame", "4", "--width", "6", "--height", "2", "-d", "uint32", "-o", str(tmp_path / "f.json"))
    document = json.loads((tmp_path / "f.json").read_text())
    assert document["tile"] == [0, 0, 6, 2] and document["algorithm"] == "pmj02-1" and document["spp"] == 4
    assert np.array_equal(np.array(document["samples"]), ppj.generate_frame(4, width=6, height=2, dtype="uint32"))


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["frame", "2", "-W", "0", "-H", "4"], "width and height must be at least 1"),
        (["frame", "2", "-W", "8", "-H", "8", "-t", "4", "0", "5", "8"], r"x0 4 \+ width 5"),
        (["frame", "2", "-W", "8", "-H", "8", "-t", "0", "0", "x", "8"], "--tile"),
        (["frame", "2000", "-W", "1920", "-H", "1080"], "spp may be at most 1024"),
        (["frame", "2", "-H", "8"], "--width"),
    ],
)
def test_bad_arguments_are_one_line(run, args, pattern) -> None:
    result = run(*args, check=False)
    stderr = result.stderr.decode()
    assert result.returncode == 2, stderr
    assert stderr.count("\n") == 1 and "Traceback" not in stderr
    assert re.search(pattern, stderr), stderr
