"""``ppj bench --http``: hands over to the HTTP load benchmark in bench/http of the source tree."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ppj_bench import core

# Entry points looked for in bench/http, in order: a shell script, or a Python program.
ENTRY_POINTS = ("run.sh", "bench.sh", "__main__.py", "run.py", "load.py", "bench.py")


def entry_point() -> Path | None:
    root = core._repo_root()
    if root is None:
        return None
    for name in ENTRY_POINTS:
        path = root / "bench" / "http" / name
        if path.is_file():
            return path
    return None


def run(argv: list[str]) -> int:
    args = [a for a in argv if a != "--http"]
    path = entry_point()
    if path is None:
        print(
            "ppj bench --http: the HTTP load benchmark (bench/http/ with one of "
            + ", ".join(ENTRY_POINTS)
            + ") is not in this source tree",
            file=sys.stderr,
        )
        return 2
    command = ["bash", str(path), *args] if path.suffix == ".sh" else [sys.executable, str(path), *args]
    return subprocess.call(command, cwd=path.parent.parent.parent)
