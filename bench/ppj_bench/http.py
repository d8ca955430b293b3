"""``ppj bench --http``: hands over to the HTTP load benchmark, bench/http/run.py of the source tree."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ppj_bench import common

ENTRY_POINT = Path("bench") / "http" / "run.py"


def entry_point() -> Path | None:
    root = common.repo_root()
    if root is None:
        return None
    path = root / ENTRY_POINT
    return path if path.is_file() else None


def run(argv: list[str]) -> int:
    args = [a for a in argv if a != "--http"]
    path = entry_point()
    if path is None:
        print(f"ppj bench --http: the HTTP load benchmark ({ENTRY_POINT}) is not in this source tree", file=sys.stderr)
        return 2
    return subprocess.call([sys.executable, str(path), *args], cwd=path.parent.parent.parent)
