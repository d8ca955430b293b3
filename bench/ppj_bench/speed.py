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


# The comparisons quoted in the README, at 4^11 samples, in the order they are listed: (key, meaning, numerator,
# denominator). A figure is "PASS:METHOD", the 4^11 median of METHOD in that pass: core (the full run), floor (cpu
# and the floors alone), f64 (the float64 pass) or peer (the Python peers); a row of the floor or f64 pass is left
# out when that pass did not run.
RATIOS: tuple[tuple[str, str, str, str], ...] = (
    (
        "paper_cpu_pj/cpu",
        "cpu backend speed-up over the published double/drand48 loop (core, 4^11)",
        "core:paper-cpu-pj",
        "core:cpu",
    ),
    (
        "cpu/memset",
        "cpu backend (all threads) time in units of a memset of the same bytes into 2 MiB pages, the floor pass"
        " (cpu and the floors alone, 4^11 float32; the memset's 32 MiB in the cache, as in a loop of memsets)",
        "floor:cpu",
        "floor:memset",
    ),
    ("cpu-1t/memset", "the same on one thread", "floor:cpu-1t", "floor:memset"),
    (
        "memset-4k/memset",
        "memset into 4 KiB pages over 2 MiB pages, the floor pass",
        "floor:memset-4k",
        "floor:memset",
    ),
    (
        "cpu/memset-nt",
        "cpu backend over non-temporal stores of the same bytes, the floor pass",
        "floor:cpu",
        "floor:memset-nt",
    ),
    (
        "cpu/memset, full run",
        "the same from the full run's 4^11 row, where the memset's 32 MiB are evicted by the other methods' traffic"
        " between calls: a cold floor, not the machine's",
        "core:cpu",
        "core:memset",
    ),
    (
        "memset-4k/memset, full run",
        "memset into 4 KiB pages over memset into 2 MiB pages (full run, 4^11)",
        "core:memset-4k",
        "core:memset",
    ),
    ("cpu/memset float64", "cpu backend over memset, float64 (64 MiB; core, 4^11)", "f64:cpu", "f64:memset"),
    ("cpu-1t/memset float64", "the same on one thread", "f64:cpu-1t", "f64:memset"),
    (
        "cpu/memset-nt float64",
        "cpu backend over non-temporal stores of the same bytes, float64 (core, 4^11)",
        "f64:cpu",
        "f64:memset-nt",
    ),
    (
        "paper_cpu_pj/vulkan-level",
        "vulkan level kernel speed-up over the published loop (core, 4^11)",
        "core:paper-cpu-pj",
        "core:vulkan-level",
    ),
    (
        "paper_cpu_pj/vulkan-index",
        "vulkan index kernel speed-up over the published loop (core, 4^11)",
        "core:paper-cpu-pj",
        "core:vulkan-index",
    ),
    (
        "sobol/cpu",
        "scrambled Sobol (scipy, float64) time over the cpu backend's (core, 4^11)",
        "peer:sobol-f64",
        "core:cpu",
    ),
    (
        "sobol/ppj.generate(cpu)",
        "scrambled Sobol over ppj.generate(backend='cpu') from Python (4^11)",
        "peer:sobol-f64",
        "peer:ppj-cpu-f32",
    ),
    (
        "numpy_f32/ppj.generate",
        "numpy default_rng().random float32 over ppj.generate(2^22) (auto, float32)",
        "peer:numpy-f32",
        "peer:ppj-auto-f32",
    ),
    (
        "cpu_pmj02/cpu",
        "pmj02-1 on the cpu backend over pj-1 on it (core, 4^11; target <= 3x)",
        "core:cpu-pmj02",
        "core:cpu",
    ),
    (
        "sobol/cpu_pmj02",
        "scrambled Sobol (scipy, float64) over pmj02-1 on the cpu backend (core, 4^11; target >= 10x)",
        "peer:sobol-f64",
        "core:cpu-pmj02",
    ),
    (
        "ppj.generate(cpu, pmj02, out)/(cpu, pj-1, out)",
        "pmj02-1 over pj-1, ppj.generate(backend='cpu', out=buf) from Python (4^11)",
        "peer:ppj-cpu-pmj02-f32-out",
        "peer:ppj-cpu-f32-out",
    ),
    (
        "sobol/ppj.generate(cpu, pmj02, out)",
        "scrambled Sobol over ppj.generate(backend='cpu', algorithm='pmj02-1', out=buf) from Python (4^11)",
        "peer:sobol-f64",
        "peer:ppj-cpu-pmj02-f32-out",
    ),
    (
        "vulkan_pmj02/vulkan-level",
        "pmj02-1 on the vulkan backend over pj-1's level kernel (core, 4^11)",
        "core:vulkan-pmj02",
        "core:vulkan-level",
    ),
    (
        "cpu_d4/cpu",
        "pj-1 with 4 padded pairs per sample over plain pj-1, cpu backend (core, 4^11: 4x the bytes)",
        "core:cpu-d4",
        "core:cpu",
    ),
    (
        "cpu_pmj02_d4/cpu_pmj02",
        "pmj02-1 with 4 padded pairs per sample over plain pmj02-1, cpu backend (core, 4^11: 4x the bytes)",
        "core:cpu-pmj02-d4",
        "core:cpu-pmj02",
    ),
)


def _ratio(key: str, meaning: str, numerator: float | None, denominator: float | None) -> dict[str, Any]:
    value = numerator / denominator if numerator is not None and denominator else None
    return {
        "key": key,
        "meaning": meaning,
        "value": value,
        "unit": "x",
        "numerator_ms": numerator,
        "denominator_ms": denominator,
    }


def _batch_ratios(batches: list[dict[str, Any]], plain: dict[str, Any] | None) -> list[dict[str, Any]]:
    """generate_many against separate calls and against one request of as many samples, for each batch run."""
    out = []
    for b in batches:
        if "median_ms" not in b["generate_many"] or "median_ms" not in b["separate_calls"]:
            continue
        suffix = "" if b is plain else f" ({batch_label(b)})"
        options = "" if b is plain else f", algorithm={b['algorithm']!r}"
        options += "" if b.get("dimensions") is None else f", dimensions={b['dimensions']}"
        out.append(
            _ratio(
                "loop/generate_many" + suffix,
                f"{b['seeds']} separate generate({b['count']}{options}) calls over one generate_many call",
                b["separate_calls"]["median_ms"],
                b["generate_many"]["median_ms"],
            )
        )
        total = b["count"] * b["seeds"]
        for many, one, what in (
            ("generate_many", "one_request", "new arrays"),
            ("generate_many_out", "one_request_out", "out="),
        ):
            if "median_ms" in b.get(many, {}) and "median_ms" in b.get(one, {}):
                out.append(
                    _ratio(
                        f"{many}/{one}" + suffix,
                        f"generate_many({b['count']}, {b['seeds']} seeds{options}) over generate({total}{options})"
                        f" ({what}): the per-sample cost of a batch over that of one request of as many samples",
                        b[many]["median_ms"],
                        b[one]["median_ms"],
                    )
                )
    return out


def ratios(
    core: dict[str, Any] | None,
    peers: list[dict[str, Any]],
    batch: dict[str, Any] | None,
    core_float64: dict[str, Any] | None = None,
    extra_batches: list[dict[str, Any]] | None = None,
    core_floor: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """The comparisons quoted in the README (RATIOS), at 4^11 samples (float32 where there is a choice)."""
    passes = {"core": core, "floor": core_floor, "f64": core_float64}

    def figure(ref: str) -> float | None:
        source, _, method = ref.partition(":")
        rows = peers if source == "peer" else (passes[source] or {}).get("results", [])
        return _median(rows, method, 4**11)

    out = [
        _ratio(key, meaning, figure(numerator), figure(denominator))
        for key, meaning, numerator, denominator in RATIOS
        if numerator.partition(":")[0] not in ("floor", "f64") or passes[numerator.partition(":")[0]] is not None
    ]
    small = _median(peers, "ppj-auto-f32", 1024)
    out.append(
        {
            "key": "ppj.generate(1024) us",
            "meaning": "median time of ppj.generate(1024) (auto, float32)",
            "value": small * 1e3 if small is not None else None,
            "unit": "us",
        }
    )
    return out + _batch_ratios(([batch] if batch is not None else []) + list(extra_batches or []), batch)
