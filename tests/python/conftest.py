"""Shared fixtures of the Python tests: the test vectors, the backends, the command line."""

from __future__ import annotations

import os
import re
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

import ppj

ROOT = Path(__file__).resolve().parents[2]
ALGORITHM_MD = ROOT / "docs" / "ALGORITHM.md"
CONCRETE_BACKENDS = ("cpu-reference", "cpu", "vulkan")


@dataclass(frozen=True)
class Vector:
    """One row of the test-vector table: sample `index` of sequence `seed` is (x, y) as uint32."""

    seed: int
    index: int
    x: int
    y: int


def load_vectors(path: Path = ALGORITHM_MD) -> list[Vector]:
    """The rows between '<!-- vectors:begin -->' and '<!-- vectors:end -->' (| seed | index | x | y |)."""
    text = path.read_text(encoding="utf-8")
    match = re.search(r"<!-- vectors:begin -->(.*?)<!-- vectors:end -->", text, re.DOTALL)
    if match is None:
        raise ValueError(f"{path}: no vectors table")
    vectors = []
    for line in match.group(1).splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) != 4 or cells[0] in ("seed", "") or set(cells[0]) <= set("-: "):
            continue
        seed, index, x, y = (int(cell, 0) for cell in cells)
        vectors.append(Vector(seed, index, x, y))
    return vectors


@pytest.fixture(scope="session")
def vectors() -> list[Vector]:
    found = load_vectors()
    assert len(found) >= 50, "the vectors table looks truncated"
    return found


def vulkan_info() -> dict:
    return next(b for b in ppj.backends() if b["name"] == "vulkan")


def vulkan_built() -> bool:
    """False while the core is built without its Vulkan backend (the placeholder)."""
    info = vulkan_info()
    return info["available"] or "has no Vulkan backend" not in (info["reason"] or "")


@pytest.fixture(scope="session")
def available_backends() -> list[str]:
    """The concrete backends to compare. Vulkan is required wherever the build has it (lavapipe here)."""
    names = ["cpu-reference", "cpu"]
    if vulkan_built():
        info = vulkan_info()
        assert info["available"], f"the Vulkan backend is built but cannot run: {info['reason']}"
        names.append("vulkan")
    return names


@pytest.fixture(params=CONCRETE_BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """Each concrete backend in turn (vulkan skipped only in a build without it)."""
    name = request.param
    if name == "vulkan" and not vulkan_built():
        pytest.skip("this build of ppj has no Vulkan backend")
    if name == "vulkan":
        info = vulkan_info()
        assert info["available"], f"the Vulkan backend is built but cannot run: {info['reason']}"
    return name


@pytest.fixture(scope="session")
def ppj_command() -> str:
    """The installed `ppj` console script beside this interpreter (.venv/bin/ppj under make)."""
    candidate = Path(sys.executable).with_name("ppj")
    if candidate.exists():
        return str(candidate)
    found = shutil.which("ppj")
    assert found, "the ppj console script is not installed"
    return found


@pytest.fixture
def clean_env() -> dict[str, str]:
    """The environment for subprocesses, with the headless Vulkan loader quiet."""
    env = dict(os.environ)
    env.setdefault("XDG_RUNTIME_DIR", "/tmp")
    return env
