"""What the runs of ``ppj bench`` share: the source tree, the results folder, the JSON writer, ppj, the progress bar.

Nothing here imports another module of ppj_bench, so every module may import this one.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from tqdm import tqdm


def repo_root() -> Path | None:
    """The source tree this package sits in (bench/ppj_bench inside it), if it does."""
    here = Path(__file__).resolve().parent
    root = here.parent.parent
    if (root / "bench" / "core" / "main.cpp").is_file() and (root / "CMakeLists.txt").is_file():
        return root
    return None


def results_dir(explicit: str | None) -> Path:
    """--out-dir, else bench/results of the source tree, else ./ppj-bench-results; made if missing."""
    if explicit:
        path = Path(explicit)
    else:
        root = repo_root()
        path = root / "bench" / "results" if root is not None else Path.cwd() / "ppj-bench-results"
    path.mkdir(parents=True, exist_ok=True)
    return path


def import_ppj() -> Any | None:
    """The ppj package, or None (with a line on standard error) where it cannot be imported."""
    try:
        import ppj
    except ImportError as error:
        print(
            f"ppj bench: the ppj package cannot be imported ({error}); Python figures of ppj are skipped",
            file=sys.stderr,
        )
        return None
    return ppj


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Writes `data` to `path` through a temporary file, so a reader never sees half a file."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1, sort_keys=False)
        f.write("\n")
    os.replace(tmp, path)


class Progress:
    """One tqdm bar over a run's steps on standard error; without it (enabled False) the phases as lines."""

    def __init__(self, enabled: bool, total: int, prefix: str = "ppj bench") -> None:
        self.bar: tqdm[Any] | None = None
        self.prefix = prefix
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="step", dynamic_ncols=True, file=sys.stderr)
        self.followed = 0

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        self.close()

    def phase(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_description(text)
        else:
            print(f"{self.prefix}: {text}", file=sys.stderr)

    def tick(self) -> None:
        if self.bar is not None:
            self.bar.update(1)

    def follow(self, done: int, total: int, planned: int) -> None:
        """A sub-run's own counter (done of total) on the `planned` steps the bar reserved for it."""
        if self.bar is None:
            return
        if total != planned and self.bar.total is not None:  # the sub-run's count differs from the plan
            self.bar.total = self.bar.total - planned + total
        self.bar.update(done - self.followed)
        self.followed = done

    def write(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
