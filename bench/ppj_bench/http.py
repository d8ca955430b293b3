"""``ppj bench --http``: hands over to the HTTP load benchmark, bench/http/run.py of the source tree;
``ppj bench --fuzz-http``: to the HTTP layer's long fuzz run, bench/http/fuzz.py."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ppj_bench import common

ENTRY_POINT = Path("bench") / "http" / "run.py"
FUZZ_ENTRY_POINT = Path("bench") / "http" / "fuzz.py"


def entry_point(script: Path = ENTRY_POINT) -> Path | None:
    root = common.repo_root()
    if root is None:
        return None
    path = root / script
    return path if path.is_file() else None


def run(argv: list[str]) -> int:
    fuzz = "--fuzz-http" in argv
    flag, script, what = (
        ("--fuzz-http", FUZZ_ENTRY_POINT, "fuzz run") if fuzz else ("--http", ENTRY_POINT, "load benchmark")
    )
    args = [a for a in argv if a != flag]
    path = entry_point(script)
    if path is None:
        print(f"ppj bench {flag}: the HTTP {what} ({script}) is not in this source tree", file=sys.stderr)
        return 2
    return subprocess.call([sys.executable, str(path), *args], cwd=path.parent.parent.parent)
