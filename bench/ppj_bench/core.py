"""Finding and running the C++ core benchmark, ``ppj_core_bench``."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sysconfig
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ppj_bench import common

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

BINARY = "ppj_core_bench"


class CoreBenchError(RuntimeError):
    """The core benchmark program is missing or failed."""


def candidates() -> list[Path]:
    """Where ppj_core_bench may be: inside the installed ppj package, the build trees of a source
    checkout, PATH."""
    found: list[Path] = []
    try:
        import importlib.util

        spec = importlib.util.find_spec("ppj")
        for location in (spec.submodule_search_locations or []) if spec else []:
            found.append(Path(location) / "bin" / BINARY)
    except (ImportError, ValueError):
        pass
    for key in ("platlib", "purelib"):
        found.append(Path(sysconfig.get_paths()[key]) / "ppj" / "bin" / BINARY)
    root = common.repo_root()
    if root is not None:
        trees = [p for p in root.glob("build*/bench/" + BINARY)]
        trees += [p for p in root.glob("build*/*/bench/" + BINARY)]
        trees.sort(key=lambda p: p.stat().st_mtime if p.exists() else 0, reverse=True)
        found += trees
    on_path = shutil.which(BINARY)
    if on_path:
        found.append(Path(on_path))
    unique: list[Path] = []
    for p in found:
        if p not in unique:
            unique.append(p)
    return unique


def find(explicit: str | None = None) -> Path:
    if explicit:
        path = Path(explicit)
        if not (path.is_file() and os.access(path, os.X_OK)):
            raise CoreBenchError(f"--core-bench must name the ppj_core_bench executable; '{explicit}' is not one")
        return path
    # The newest build wins: an installed copy can be older than a build tree's (or the reverse).
    found = [p for p in candidates() if p.is_file() and os.access(p, os.X_OK)]
    if found:
        return max(found, key=lambda p: p.stat().st_mtime)
    raise CoreBenchError(
        "ppj_core_bench not found (looked in the ppj package's bin/, build*/bench/ of the source tree and PATH): "
        "build it with 'cmake -S . -B build -G Ninja && cmake --build build --target ppj_core_bench', "
        "or pass --core-bench PATH"
    )


def describe(binary: Path) -> str:
    """Where the binary is, without this machine's directories: 'ppj package: bin/ppj_core_bench',
    a path inside the source tree, or the bare name."""
    parts = binary.resolve().parts
    if "site-packages" in parts or "dist-packages" in parts:
        return "ppj package: bin/" + binary.name
    root = common.repo_root()
    if root is not None:
        try:
            return str(binary.resolve().relative_to(root.resolve()))
        except ValueError:
            pass
    return binary.name


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("XDG_RUNTIME_DIR", tempfile.gettempdir())  # quiets the Vulkan loader in headless runs
    return env


def run_timing(
    binary: Path,
    args: Sequence[str],
    on_progress: Callable[[int, int], None] | None = None,
    log: Callable[[str], None] | None = None,
) -> tuple[dict[str, Any], str]:
    """Runs the timing mode with --json and --progress; returns (results, printed table)."""
    with tempfile.TemporaryDirectory(prefix="ppj-bench-") as tmp:
        out_json = Path(tmp) / "core.json"
        command = [str(binary), *args, "--progress", "--json", str(out_json)]
        # stdout (the tables) goes to a file, so a long table can never fill a pipe nobody reads while
        # stderr is read line by line for the progress.
        errors: list[str] = []
        with (
            open(Path(tmp) / "stdout.txt", "w+", encoding="utf-8") as stdout,
            subprocess.Popen(command, stdout=stdout, stderr=subprocess.PIPE, text=True, env=_environment()) as process,
        ):
            assert process.stderr is not None
            for line in process.stderr:
                if line.startswith("progress "):
                    parts = line.split()
                    if on_progress is not None and len(parts) == 3:
                        on_progress(int(parts[1]), int(parts[2]))
                elif line.strip() and "XDG_RUNTIME_DIR" not in line:
                    errors.append(line.rstrip())
                    if log is not None:
                        log(line.rstrip())
            code = process.wait()
            stdout.seek(0)
            # The table without the "wrote FILE" line (a temporary file of this run).
            printed = "".join(line for line in stdout if not line.startswith("wrote "))
        if code != 0:
            raise CoreBenchError(f"{' '.join(command)} exited with {code}: {' '.join(errors[-5:])}")
        with open(out_json, encoding="utf-8") as f:
            return json.load(f), printed


def run_json_mode(binary: Path, args: Sequence[str], timeout: float = 600) -> tuple[dict[str, Any], str]:
    """Runs a mode that writes --json (e.g. --exactness)."""
    with tempfile.TemporaryDirectory(prefix="ppj-bench-") as tmp:
        out_json = Path(tmp) / "out.json"
        command = [str(binary), *args, "--json", str(out_json)]
        done = subprocess.run(command, capture_output=True, text=True, env=_environment(), timeout=timeout, check=False)
        if done.returncode != 0:
            raise CoreBenchError(f"{' '.join(command)} exited with {done.returncode}: {done.stderr.strip()[-500:]}")
        with open(out_json, encoding="utf-8") as f:
            return json.load(f), done.stdout


def points(binary: Path, method: str, count: int, seed: int, seeds: int) -> npt.NDArray[np.float64]:
    """Samples of the bench-only generators (paper-cpu-pj, naive-float32-pj) as a float64 array (seeds, count, 2)."""
    import numpy as np

    command = [str(binary), "--points", method, "--count", str(count), "--seed", str(seed), "--seeds", str(seeds)]
    done = subprocess.run(command, capture_output=True, env=_environment(), timeout=600, check=False)
    if done.returncode != 0:
        raise CoreBenchError(f"{' '.join(command)} exited with {done.returncode}: {done.stderr.decode()[-500:]}")
    values = np.frombuffer(done.stdout, dtype="<f8")
    if values.size != seeds * count * 2:
        raise CoreBenchError(f"{' '.join(command)} wrote {values.size} values, expected {seeds * count * 2}")
    return values.reshape(seeds, count, 2)
