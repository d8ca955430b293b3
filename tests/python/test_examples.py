"""The embedding examples, built by ctest against an installed ppj, print what ppj.generate returns.

ctest (`make test-cpp`, before `make test-python`) installs ppj into a prefix in the build tree and builds
examples/cpp (find_package(ppj)) and examples/glsl (a shader that includes only the installed ppj/*.glsl) against
it. Here their output is held against the Python package itself: same uint32 bits, same float32 values.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from ppj_test_support import ROOT

import ppj

EMBEDDING = ROOT / "build" / "tests" / "embedding"
EXAMPLES = {
    "cpp": EMBEDDING / "example-cpp" / "ppj_example",
    "cpp-library": EMBEDDING / "example-cpp" / "ppj_example",
    "glsl": EMBEDDING / "example-glsl" / "ppj_glsl_example",
}
# (algorithm, seed, offset, count, pair): both ends of the index space, every algorithm, padded pairs (sobol-1:
# an odd pair, Sobol' dimensions 2 and 3 of its domain, and an even one of a shuffled domain).
CASES = [
    ("pj-1", 7, 0, 64, 0),
    ("pj-1", 2**64 - 1, 2**32 - 64, 64, 0),
    ("pmj02-1", 0, 65536, 64, 5),
    ("pmj02-1", 2**64 - 1, 2**32 - 64, 64, 63),
    ("pj-1", 12345, 100000, 32, 1),
    ("sobol-1", 7, 0, 64, 1),
    ("sobol-1", 2**64 - 1, 2**32 - 64, 64, 63),
    ("sobol-1", 3, 65536, 64, 4),
]


def example(name: str) -> Path:
    path = EXAMPLES[name]
    if not path.exists():
        if os.environ.get("CI"):
            pytest.fail(f"{path.relative_to(ROOT)} is missing: ctest (make test-cpp) builds it before the Python tests")
        pytest.skip(f"{path.relative_to(ROOT)} is not built (run make test-cpp first)")
    return path


@pytest.mark.parametrize("name", sorted(EXAMPLES))
@pytest.mark.parametrize(("algorithm", "seed", "offset", "count", "pair"), CASES)
def test_example_prints_what_ppj_generate_returns(
    name: str, algorithm: str, seed: int, offset: int, count: int, pair: int
) -> None:
    args = [str(example(name)), "--algorithm", algorithm, "--seed", str(seed), "--offset", str(offset)]
    args += ["--count", str(count), "--pair", str(pair)]
    if name == "cpp-library":
        args.append("--library")
    env = dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))
    result = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False, env=env)
    assert result.returncode == 0, result.stderr
    rows = [line.split() for line in result.stdout.splitlines()]
    assert len(rows) == count, result.stdout[-2000:]

    kwargs = {"offset": offset, "algorithm": algorithm}
    if pair > 0:
        kwargs["dimensions"] = pair + 1
    bits = ppj.generate(count, seed, dtype="uint32", **kwargs)
    floats = ppj.generate(count, seed, dtype="float32", **kwargs)
    if pair > 0:
        bits, floats = bits[:, pair], floats[:, pair]

    assert [int(r[0]) for r in rows] == list(range(offset, offset + count))
    assert np.array_equal(np.array([[int(r[1]), int(r[2])] for r in rows], dtype=np.uint32), bits)
    assert np.array_equal(np.array([[float(r[3]), float(r[4])] for r in rows], dtype=np.float32), floats)
