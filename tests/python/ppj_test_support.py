"""Helpers of the Python tests: the test vectors of docs/ALGORITHM.md and the Vulkan build state."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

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


def vulkan_info() -> dict:
    return next(b for b in ppj.backends() if b["name"] == "vulkan")


def vulkan_built() -> bool:
    """False while the core is built without its Vulkan backend (the placeholder)."""
    info = vulkan_info()
    return info["available"] or "has no Vulkan backend" not in (info["reason"] or "")
