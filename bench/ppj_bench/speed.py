"""``ppj bench``: the core benchmark, the Python peers, and the ratios the README quotes."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ppj_bench import timing

# Peer name -> what it is (the exact expression timed).
PEERS = {
    "sobol-f64": "scipy.stats.qmc.Sobol(d=2, scramble=True).random(n)",
    "numpy-f32": "numpy.random.default_rng().random((n, 2), dtype=numpy.float32)",
    "numpy-f64": "numpy.random.default_rng().random((n, 2))",
    "ppj-auto-f32": "ppj.generate(n)  (backend auto, float32, new array)",
    "ppj-cpu-f32": "ppj.generate(n, backend='cpu')",
    "ppj-vulkan-f32": "ppj.generate(n, backend='vulkan')",
    "ppj-cpu-f64": "ppj.generate(n, dtype='float64', backend='cpu')",
    "ppj-cpu-pmj02-f32": "ppj.generate(n, backend='cpu', algorithm='pmj02-1')",
    "ppj-cpu-f32-out": "ppj.generate(n, backend='cpu', out=buf)  (buf: a float32 (n, 2) array made once)",
    "ppj-cpu-pmj02-f32-out": "ppj.generate(n, backend='cpu', algorithm='pmj02-1', out=buf)",
}


# The methods of the float64 pass of the core benchmark (4^11 only).
FLOAT64_METHODS = "cpu,cpu-1t,memset,memset-4k,memset-nt"


def vulkan_available(ppj: Any) -> bool:
    try:
        return any(b["name"] == "vulkan" and b["available"] for b in ppj.backends())
    except Exception:
        return False


def peer_methods(n: int, ppj: Any | None, vulkan: bool) -> dict[str, Callable[[], Any]]:
    import numpy as np
    from scipy.stats import qmc

    methods: dict[str, Callable[[], Any]] = {
        "sobol-f64": lambda: qmc.Sobol(d=2, scramble=True).random(n),
        "numpy-f32": lambda: np.random.default_rng().random((n, 2), dtype=np.float32),
        "numpy-f64": lambda: np.random.default_rng().random((n, 2)),
    }
    if ppj is not None:
        methods["ppj-auto-f32"] = lambda: ppj.generate(n)
        methods["ppj-cpu-f32"] = lambda: ppj.generate(n, backend="cpu")
        if vulkan:
            methods["ppj-vulkan-f32"] = lambda: ppj.generate(n, backend="vulkan")
        methods["ppj-cpu-f64"] = lambda: ppj.generate(n, dtype="float64", backend="cpu")
        if "pmj02-1" in getattr(ppj, "ALGORITHMS", ()):
            buf = np.empty((n, 2), dtype=np.float32)
            methods["ppj-cpu-pmj02-f32"] = lambda: ppj.generate(n, backend="cpu", algorithm="pmj02-1")
            methods["ppj-cpu-f32-out"] = lambda: ppj.generate(n, backend="cpu", out=buf)
            methods["ppj-cpu-pmj02-f32-out"] = lambda: ppj.generate(n, backend="cpu", algorithm="pmj02-1", out=buf)
    return methods


def run_peers(
    counts: list[int], runs: int, target_s: float, ppj: Any | None, tick: Callable[[], None]
) -> list[dict[str, Any]]:
    vulkan = ppj is not None and vulkan_available(ppj)
    rows: list[dict[str, Any]] = []
    for n in counts:
        measured = timing.interleaved(peer_methods(n, ppj, vulkan), runs, target_s, tick)
        for name, figures in measured.items():
            row = {"method": name, "count": n, **figures}
            if "median_ms" in figures:
                row["ns_per_sample"] = figures["median_ms"] * 1e6 / n
            rows.append(row)
    return rows


# The batches measured beside the plain pj-1 one: (algorithm, dimensions).
EXTRA_BATCHES: tuple[tuple[str, int | None], ...] = (("pj-1", 4), ("pmj02-1", None), ("pmj02-1", 4))


def batch_label(batch: dict[str, Any]) -> str:
    """How the ratios and tables name a batch: "pj-1", "pj-1, dimensions=4", ..."""
    dimensions = batch.get("dimensions")
    return str(batch.get("algorithm", "pj-1")) + ("" if dimensions is None else f", dimensions={dimensions}")


def batch_vs_loop(
    ppj: Any,
    runs: int,
    tick: Callable[[], None],
    seeds: int = 65536,
    count: int = 16,
    algorithm: str = "pj-1",
    dimensions: int | None = None,
) -> dict[str, Any]:
    """One generate_many call for `seeds` seeds of `count` samples against one generate call per seed,
    and against one request of as many samples (each with a new array and with out=)."""
    import numpy as np

    seed_array = np.arange(seeds, dtype=np.uint64)
    total = seeds * count
    pair = () if dimensions is None else (dimensions,)
    many_out = np.empty((seeds, count, *pair, 2), dtype=np.float32)
    one_out = np.empty((total, *pair, 2), dtype=np.float32)
    options = {"algorithm": algorithm, "dimensions": dimensions}

    def many() -> Any:
        return ppj.generate_many(count, seed_array, **options)

    def loop() -> None:
        generate = ppj.generate
        for s in range(seeds):
            generate(count, seed=s, **options)

    # Same bits either way (checked once, outside the clock).
    batch = many()
    for s in (0, 1, seeds // 2, seeds - 1):
        if not np.array_equal(batch[s], ppj.generate(count, seed=s, **options)):
            raise AssertionError(f"generate_many row {s} differs from generate(seed={s}) ({options})")
    methods = {
        "generate_many": many,
        "loop": loop,
        "generate_many_out": lambda: ppj.generate_many(count, seed_array, out=many_out, **options),
        "one_request": lambda: ppj.generate(total, **options),
        "one_request_out": lambda: ppj.generate(total, out=one_out, **options),
    }
    measured = timing.interleaved(methods, runs, 0.0, tick, warm=True)
    return {
        "seeds": seeds,
        "count": count,
        "algorithm": algorithm,
        "dimensions": dimensions,
        "generate_many": measured["generate_many"],
        "separate_calls": measured["loop"],
        "generate_many_out": measured["generate_many_out"],
        "one_request": measured["one_request"],
        "one_request_out": measured["one_request_out"],
    }


def _median(rows: list[dict[str, Any]], method: str, count: int) -> float | None:
    for row in rows:
        if row.get("method") == method and row.get("count") == count and "median_ms" in row:
            return float(row["median_ms"])
    return None


def ratios(
    core: dict[str, Any] | None,
    peers: list[dict[str, Any]],
    batch: dict[str, Any] | None,
    core_float64: dict[str, Any] | None = None,
    extra_batches: list[dict[str, Any]] | None = None,
    core_floor: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """The comparisons quoted in the README, at 4^11 samples (float32 where there is a choice)."""
    n = 4**11
    core_rows = core.get("results", []) if core else []
    names = (
        "paper-cpu-pj",
        "cpu",
        "cpu-1t",
        "memset",
        "memset-4k",
        "memset-nt",
        "vulkan-level",
        "vulkan-index",
        "cpu-pmj02",
        "vulkan-pmj02",
        "cpu-d4",
        "cpu-pmj02-d4",
    )
    c = {m: _median(core_rows, m, n) for m in names}
    rows64 = core_float64.get("results", []) if core_float64 else []
    c64 = {m: _median(rows64, m, n) for m in ("cpu", "cpu-1t", "memset", "memset-nt")}
    floor_rows = core_floor.get("results", []) if core_floor else []
    f = {m: _median(floor_rows, m, n) for m in ("cpu", "cpu-1t", "memset", "memset-4k", "memset-nt")}
    p = {
        m: _median(peers, m, n)
        for m in (
            "sobol-f64",
            "numpy-f32",
            "ppj-auto-f32",
            "ppj-cpu-f32",
            "ppj-cpu-f32-out",
            "ppj-cpu-pmj02-f32-out",
        )
    }
    out: list[dict[str, Any]] = []

    def add(key: str, meaning: str, numerator: float | None, denominator: float | None, unit: str = "x") -> None:
        value = numerator / denominator if numerator is not None and denominator else None
        out.append(
            {
                "key": key,
                "meaning": meaning,
                "value": value,
                "unit": unit,
                "numerator_ms": numerator,
                "denominator_ms": denominator,
            }
        )

    add(
        "paper_cpu_pj/cpu",
        "cpu backend speed-up over the published double/drand48 loop (core, 4^11)",
        c["paper-cpu-pj"],
        c["cpu"],
    )
    if core_floor is not None:
        add(
            "cpu/memset",
            "cpu backend (all threads) time in units of a memset of the same bytes into 2 MiB pages, the floor pass"
            " (cpu and the floors alone, 4^11 float32; the memset's 32 MiB in the cache, as in a loop of memsets)",
            f["cpu"],
            f["memset"],
        )
        add("cpu-1t/memset", "the same on one thread", f["cpu-1t"], f["memset"])
        add("memset-4k/memset", "memset into 4 KiB pages over 2 MiB pages, the floor pass", f["memset-4k"], f["memset"])
        add(
            "cpu/memset-nt",
            "cpu backend over non-temporal stores of the same bytes, the floor pass",
            f["cpu"],
            f["memset-nt"],
        )
    add(
        "cpu/memset, full run",
        "the same from the full run's 4^11 row, where the memset's 32 MiB are evicted by the other methods' traffic"
        " between calls: a cold floor, not the machine's",
        c["cpu"],
        c["memset"],
    )
    add(
        "memset-4k/memset, full run",
        "memset into 4 KiB pages over memset into 2 MiB pages (full run, 4^11)",
        c["memset-4k"],
        c["memset"],
    )
    if core_float64 is not None:
        add("cpu/memset float64", "cpu backend over memset, float64 (64 MiB; core, 4^11)", c64["cpu"], c64["memset"])
        add("cpu-1t/memset float64", "the same on one thread", c64["cpu-1t"], c64["memset"])
        add(
            "cpu/memset-nt float64",
            "cpu backend over non-temporal stores of the same bytes, float64 (core, 4^11)",
            c64["cpu"],
            c64["memset-nt"],
        )

    add(
        "paper_cpu_pj/vulkan-level",
        "vulkan level kernel speed-up over the published loop (core, 4^11)",
        c["paper-cpu-pj"],
        c["vulkan-level"],
    )
    add(
        "paper_cpu_pj/vulkan-index",
        "vulkan index kernel speed-up over the published loop (core, 4^11)",
        c["paper-cpu-pj"],
        c["vulkan-index"],
    )
    add(
        "sobol/cpu",
        "scrambled Sobol (scipy, float64) time over the cpu backend's (core, 4^11)",
        p["sobol-f64"],
        c["cpu"],
    )
    add(
        "sobol/ppj.generate(cpu)",
        "scrambled Sobol over ppj.generate(backend='cpu') from Python (4^11)",
        p["sobol-f64"],
        p["ppj-cpu-f32"],
    )
    add(
        "numpy_f32/ppj.generate",
        "numpy default_rng().random float32 over ppj.generate(2^22) (auto, float32)",
        p["numpy-f32"],
        p["ppj-auto-f32"],
    )
    add(
        "cpu_pmj02/cpu",
        "pmj02-1 on the cpu backend over pj-1 on it (core, 4^11; target <= 3x)",
        c["cpu-pmj02"],
        c["cpu"],
    )
    add(
        "sobol/cpu_pmj02",
        "scrambled Sobol (scipy, float64) over pmj02-1 on the cpu backend (core, 4^11; target >= 10x)",
        p["sobol-f64"],
        c["cpu-pmj02"],
    )
    add(
        "ppj.generate(cpu, pmj02, out)/(cpu, pj-1, out)",
        "pmj02-1 over pj-1, ppj.generate(backend='cpu', out=buf) from Python (4^11)",
        p["ppj-cpu-pmj02-f32-out"],
        p["ppj-cpu-f32-out"],
    )
    add(
        "sobol/ppj.generate(cpu, pmj02, out)",
        "scrambled Sobol over ppj.generate(backend='cpu', algorithm='pmj02-1', out=buf) from Python (4^11)",
        p["sobol-f64"],
        p["ppj-cpu-pmj02-f32-out"],
    )
    add(
        "vulkan_pmj02/vulkan-level",
        "pmj02-1 on the vulkan backend over pj-1's level kernel (core, 4^11)",
        c["vulkan-pmj02"],
        c["vulkan-level"],
    )
    add(
        "cpu_d4/cpu",
        "pj-1 with 4 padded pairs per sample over plain pj-1, cpu backend (core, 4^11: 4x the bytes)",
        c["cpu-d4"],
        c["cpu"],
    )
    add(
        "cpu_pmj02_d4/cpu_pmj02",
        "pmj02-1 with 4 padded pairs per sample over plain pmj02-1, cpu backend (core, 4^11: 4x the bytes)",
        c["cpu-pmj02-d4"],
        c["cpu-pmj02"],
    )
    small = _median(peers, "ppj-auto-f32", 1024)
    out.append(
        {
            "key": "ppj.generate(1024) us",
            "meaning": "median time of ppj.generate(1024) (auto, float32)",
            "value": small * 1e3 if small is not None else None,
            "unit": "us",
        }
    )
    for b in ([batch] if batch is not None else []) + list(extra_batches or []):
        if "median_ms" not in b["generate_many"] or "median_ms" not in b["separate_calls"]:
            continue
        plain = b is batch
        suffix = "" if plain else f" ({batch_label(b)})"
        options = "" if plain else f", algorithm={b['algorithm']!r}"
        options += "" if b.get("dimensions") is None else f", dimensions={b['dimensions']}"
        add(
            "loop/generate_many" + suffix,
            f"{b['seeds']} separate generate({b['count']}{options}) calls over one generate_many call",
            b["separate_calls"]["median_ms"],
            b["generate_many"]["median_ms"],
        )
        total = b["count"] * b["seeds"]
        for many, one, what in (
            ("generate_many", "one_request", "new arrays"),
            ("generate_many_out", "one_request_out", "out="),
        ):
            if "median_ms" in b.get(many, {}) and "median_ms" in b.get(one, {}):
                add(
                    f"{many}/{one}" + suffix,
                    f"generate_many({b['count']}, {b['seeds']} seeds{options}) over generate({total}{options})"
                    f" ({what}): the per-sample cost of a batch over that of one request of as many samples",
                    b[many]["median_ms"],
                    b[one]["median_ms"],
                )
    return out
