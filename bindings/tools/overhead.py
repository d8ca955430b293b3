"""What the Python layer costs: ppj.generate(N) against the C++ core alone, and `import ppj`.

    .venv/bin/python bindings/tools/overhead.py [--json FILE]

The core alone is timed in C++ (ppj._core._core_call_seconds: generate_into() into a reused
buffer), call by call; the Python calls one by one with time.perf_counter_ns. Medians; prints
a table, and writes JSON with --json. Numbers from a shared or loaded machine are indicative.
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import statistics
import subprocess
import sys
import time

import numpy as np

import ppj
from ppj import _core

CALLS = 20000  # timed calls per figure


def per_call(fn) -> float:
    """Median seconds of single calls, less the timer's own cost.

    Medians of single calls, on both sides (the core's figures are medians of calls timed in
    C++), so that a busy machine's preemptions, which inflate means, do not count.
    """
    for _ in range(1000):
        fn()
    clock = time.perf_counter_ns
    timer = statistics.median([-clock() + clock() for _ in range(CALLS)])
    times = []
    for _ in range(CALLS):
        start = clock()
        fn()
        times.append(clock() - start)
    return max(0.0, statistics.median(times) - timer) * 1e-9


def core(count: int, backend: str) -> float:
    _core._core_call_seconds(count, 0, 0, "float32", backend, 1000)
    return statistics.median(_core._core_call_seconds(count, 0, 0, "float32", backend, CALLS))


def import_costs(runs: int = 21) -> dict[str, float]:
    """Wall time of a fresh `python -c "import ppj"` less `python -c pass`, and -X importtime's figures."""

    def once(code: str) -> float:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        return time.perf_counter() - start

    # Interleaved, so that a change of the machine's load falls on all three alike.
    walls: dict[str, list[float]] = {"pass": [], "import ppj": [], "import numpy": []}
    for _ in range(runs):
        for code, times in walls.items():
            times.append(once(code))
    base, with_ppj, with_numpy = (statistics.median(walls[c]) for c in ("pass", "import ppj", "import numpy"))
    cumulative: dict[str, list[int]] = {}
    for _ in range(runs):
        text = subprocess.run(
            [sys.executable, "-X", "importtime", "-c", "import ppj"], check=True, capture_output=True, text=True
        ).stderr
        for line in text.splitlines():
            match = re.match(r"import time:\s+(\d+) \|\s+(\d+) \|(\s*)(\S+)$", line)
            if match and match.group(4) in ("ppj", "ppj._core", "numpy"):
                cumulative.setdefault(match.group(4), []).append(int(match.group(2)))
    first = []
    for _ in range(runs):
        code = "import time, ppj; t = time.perf_counter(); ppj.generate(1024); print(time.perf_counter() - t)"
        first.append(float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True).stdout))
    result = {
        "first_call_s": statistics.median(first),
        "python_startup_s": base,
        "import_ppj_wall_s": with_ppj - base,
        "import_numpy_wall_s": with_numpy - base,
    }
    for name, values in cumulative.items():
        result[f"importtime_{name}_cumulative_s"] = statistics.median(values) * 1e-6
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = parser.parse_args()

    rows = []
    for count in (0, 16, 1024, 16384):
        out = np.empty((count, 2), np.float32)
        core_s = core(count, "auto")
        new_s = per_call(lambda count=count: ppj.generate(count))
        out_s = per_call(lambda count=count, out=out: ppj.generate(count, out=out))
        rows.append({"count": count, "core_s": core_s, "generate_s": new_s, "generate_out_s": out_s})
    many_s = per_call(lambda: ppj.generate_many(1024, [1, 2, 3, 4]))
    imports = import_costs()

    print(f"ppj {ppj.__version__} on {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    print(f"{'count':>7} {'core us':>9} {'generate us':>12} {'overhead us':>12} {'out= us':>9} {'overhead us':>12}")
    for r in rows:
        print(
            f"{r['count']:>7} {r['core_s'] * 1e6:>9.2f} {r['generate_s'] * 1e6:>12.2f} "
            f"{(r['generate_s'] - r['core_s']) * 1e6:>12.2f} {r['generate_out_s'] * 1e6:>9.2f} "
            f"{(r['generate_out_s'] - r['core_s']) * 1e6:>12.2f}"
        )
    print(f"generate_many(1024, 4 seeds): {many_s * 1e6:.2f} us")
    print(
        f"import ppj: {imports['import_ppj_wall_s'] * 1e3:.1f} ms over a bare interpreter "
        f"(numpy alone {imports['import_numpy_wall_s'] * 1e3:.1f} ms); -X importtime cumulative: "
        + ", ".join(
            f"{k[len('importtime_') : -len('_cumulative_s')]} {v * 1e3:.1f} ms"
            for k, v in imports.items()
            if k.startswith("importtime")
        )
    )
    print(
        f"first ppj.generate(1024) in a fresh process: {imports['first_call_s'] * 1e3:.1f} ms "
        "(imports numpy, makes the cpu backend and its threads; Vulkan is not opened)"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(
                {"version": ppj.__version__, "calls": rows, "generate_many_1024x4_s": many_s, **imports}, f, indent=2
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
