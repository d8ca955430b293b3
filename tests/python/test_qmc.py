"""ppj.qmc: the engines against ppj.generate, and the checks scipy's own test suite applies to its engines
(scipy/stats/tests/test_qmc.py: shapes, bounds, continuing, reset, fast_forward, integers, reproducibility, the
consumption of a Generator, the distribution), written for ppj's engines, plus the ends of the ranges."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import ppj

qmc = pytest.importorskip("scipy.stats.qmc")
import ppj.qmc as engines  # noqa: E402  (after the skip: scipy is an optional dependency)

ALGORITHMS = list(ppj.ALGORITHMS)
END = ppj.INDEX_SPACE
COUNTS = [0, 1, 2, 3, 4, 5, 15, 16, 17, 63, 64, 65, 255, 256, 257, 1023, 1024, 1025]


@pytest.fixture(params=ALGORITHMS)
def engine_class(request: pytest.FixtureRequest) -> type[engines.Engine]:
    return engines.ENGINES[request.param]


def window(algorithm: str, seed: int, offset: int, count: int, d: int, backend: str = "auto") -> np.ndarray:
    """What an engine of d coordinates must draw: samples [offset, offset + count) as generate makes them."""
    pairs = (d + 1) // 2
    rows = ppj.generate(count, seed, offset=offset, dtype="float64", algorithm=algorithm, dimensions=pairs,
                        backend=backend)  # fmt: skip
    return rows.reshape(count, 2 * pairs)[:, :d]


def test_every_algorithm_has_an_engine_named_for_it() -> None:
    names = {row[0]: row[1] for row in engines.ENGINE_TABLE}
    assert set(engines.ENGINES) == set(ppj.ALGORITHMS)
    for algorithm, engine in engines.ENGINES.items():
        assert engine.__name__ == names[algorithm]
        assert getattr(engines, engine.__name__) is engine
        assert engine.__name__ in engines.__all__
        assert issubclass(engine, qmc.QMCEngine)
        assert engine.algorithm == algorithm
        assert algorithm in (engine.__doc__ or "")
    assert engines.PJ1.algorithm == "pj-1"
    assert engines.PMJ02.algorithm == "pmj02-1"
    assert engines.MAXDIM == 2 * ppj.MAX_DIMENSIONS == 128


def test_import_ppj_does_not_import_scipy() -> None:
    code = "import sys, ppj; ppj.generate(4, 1); print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_without_scipy_the_import_error_names_the_extra() -> None:
    # sys.modules["scipy"] = None makes `import scipy` fail as it does where scipy is not installed.
    code = (
        "import sys\nsys.modules['scipy'] = None\nimport ppj\n"
        "try:\n    import ppj.qmc\nexcept ImportError as e:\n    print('ImportError:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("ImportError:"), out.stdout + out.stderr
    assert "ppj[qmc]" in out.stdout and "scipy" in out.stdout


def test_base_class_is_not_an_engine() -> None:
    with pytest.raises(TypeError, match=r"base class"):
        engines.Engine(d=2, seed=1)


# --- the engines equal ppj.generate ---------------------------------------------------------------------------


@pytest.mark.parametrize("n", COUNTS)
def test_integer_seed_is_the_sequence_seed(engine_class: type[engines.Engine], n: int) -> None:
    sample = engine_class(d=2, seed=7).random(n)
    expected = ppj.generate(n, 7, algorithm=engine_class.algorithm, dtype="float64")
    assert sample.dtype == np.float64 and sample.shape == (n, 2)
    assert np.array_equal(sample, expected)


@pytest.mark.parametrize("seed", [0, 1, 2**32, 2**64 - 1, np.uint64(2**64 - 1), np.int64(5)])
def test_seeds_at_the_ends(engine_class: type[engines.Engine], seed: int) -> None:
    engine = engine_class(d=2, seed=seed)
    assert engine.seed == int(seed) and type(engine.seed) is int
    expected = ppj.generate(64, int(seed), algorithm=engine_class.algorithm, dtype="float64")
    assert np.array_equal(engine.random(64), expected)


@pytest.mark.parametrize("d", [1, 2, 3, 4, 5, 8, 127, 128])
def test_consecutive_draws_are_one_larger_window(engine_class: type[engines.Engine], d: int) -> None:
    engine = engine_class(d=d, seed=2**64 - 1)
    draws = [engine.random(n) for n in (0, 1, 3, 12, 48, 0, 192, 1)]
    total = sum(len(x) for x in draws)
    assert engine.num_generated == total == 257
    expected = window(engine_class.algorithm, 2**64 - 1, 0, total, d)
    assert np.array_equal(np.concatenate(draws), expected)


def test_d_counts_coordinates_in_pairs(engine_class: type[engines.Engine]) -> None:
    algorithm = engine_class.algorithm
    pairs = ppj.generate(32, 3, algorithm=algorithm, dtype="float64", dimensions=3)  # (32, 3, 2)
    assert np.array_equal(engine_class(d=2, seed=3).random(32), pairs[:, 0, :])
    assert np.array_equal(engine_class(d=4, seed=3).random(32), pairs[:, :2, :].reshape(32, 4))
    odd = engine_class(d=5, seed=3).random(32)
    assert np.array_equal(odd, pairs.reshape(32, 6)[:, :5])
    assert np.array_equal(engine_class(d=1, seed=3).random(32)[:, 0], pairs[:, 0, 0])


def test_every_backend_draws_the_same_bits(engine_class: type[engines.Engine], backend: str) -> None:
    for d in (2, 6):
        here = engine_class(d=d, seed=11, backend=backend)
        here.fast_forward(1000)
        expected = window(engine_class.algorithm, 11, 1000, 300, d, backend="cpu-reference")
        assert np.array_equal(here.random(300), expected), (backend, d)


# --- scipy's engine checks, for ppj ----------------------------------------------------------------------------


def test_shapes_and_bounds(engine_class: type[engines.Engine]) -> None:
    for d in (1, 2, 3, 128):
        engine = engine_class(d=d, seed=5)
        assert engine.d == d
        assert engine.random(0).shape == (0, d)
        assert engine.random().shape == (1, d)
        sample = engine.random(4096)
        assert sample.shape == (4096, d) and sample.dtype == np.float64
        assert np.all(sample >= 0) and np.all(sample < 1)
    assert engine.num_generated == 4097


def test_reset_repeats_the_sequence(engine_class: type[engines.Engine]) -> None:
    for seed in (9, np.random.default_rng(170382760648021597650530316304495310428), None):
        engine = engine_class(d=3, seed=seed)
        reference = engine.random(8)
        assert engine.reset() is engine
        assert engine.num_generated == 0
        assert np.array_equal(engine.random(8), reference)
        engine.reset()
        assert np.array_equal(engine.integers(1000, n=8), np.floor(reference * 1000).astype(np.int64))


def test_fast_forward_skips_without_drawing(engine_class: type[engines.Engine]) -> None:
    reference = engine_class(d=2, seed=4).random(8)
    engine = engine_class(d=2, seed=4)
    assert engine.fast_forward(4) is engine
    assert engine.num_generated == 4
    assert np.array_equal(engine.random(4), reference[4:])
    # Alternate fast forwarding with sampling, as scipy's test does.
    engine.reset()
    even = []
    for i in range(8):
        if i % 2 == 0:
            even.append(engine.random())
        else:
            engine.fast_forward(1)
    assert np.array_equal(np.concatenate(even), reference[::2])
    assert engine.fast_forward(0).num_generated == 8


def test_a_generator_draws_the_seed_as_scipy_engines_do(engine_class: type[engines.Engine]) -> None:
    # The same Generator state gives the same engine; the Generator itself is not advanced (a child is spawned),
    # and engines made one after another from one Generator differ (scipy's test_consume_prng_state).
    first = engine_class(d=2, seed=np.random.default_rng(0xA29CABB11CFDF44FF6CAC8BEC254C2A0))
    again = engine_class(d=2, rng=np.random.default_rng(0xA29CABB11CFDF44FF6CAC8BEC254C2A0))
    assert first.seed == again.seed and 0 <= first.seed <= ppj.MAX_SEED
    assert np.array_equal(first.random(16), ppj.generate(16, first.seed, algorithm=first.algorithm, dtype="float64"))
    rng = np.random.default_rng(0xA29CABB11CFDF44FF6CAC8BEC254C2A0)
    state = rng.bit_generator.state
    made = [engine_class(d=2, seed=rng) for _ in range(3)]
    assert rng.bit_generator.state == state
    assert len({engine.seed for engine in made}) == 3
    samples = [engine.random(4) for engine in made]
    assert not np.array_equal(samples[0], samples[1]) and not np.array_equal(samples[0], samples[2])
    # None: fresh entropy, so two engines differ (a 1 in 2^64 chance aside).
    assert engine_class(d=2).seed != engine_class(d=2).seed


def test_integers_as_scipy_documents(engine_class: type[engines.Engine]) -> None:
    engine = engine_class(d=1, seed=231195739755290648063853336582377368684 % 2**64)
    sample = engine.integers(1, n=10)
    assert sample.dtype == np.int64 and np.array_equal(np.unique(sample), [0])
    assert np.array_equal(np.unique(engine.integers(1, n=10, endpoint=True)), [0, 1])
    low, high = -5, 7
    engine.reset()
    reference = np.floor(engine.random(20) * (high - low) + low).astype(np.int64)
    engine.reset()
    assert np.array_equal(engine.integers(low, u_bounds=high, n=20), reference)
    sample = engine.integers(low, u_bounds=high, n=100)
    assert (sample.min(), sample.max()) == (low, high - 1)
    sample = engine.integers(low, u_bounds=high, n=100, endpoint=True)
    assert (sample.min(), sample.max()) == (low, high)
    # In d dimensions, per coordinate bounds.
    rng = np.random.default_rng(3716505122102428560615700415287450951)
    lows = rng.integers(low=-5, high=-1, size=10)
    highs = rng.integers(low=1, high=5, size=10, endpoint=True)
    engine = engine_class(d=10, seed=rng)
    sample = engine.integers(lows, u_bounds=highs, n=100)
    assert np.array_equal(sample.min(axis=0), lows) and np.array_equal(sample.max(axis=0), highs - 1)
    with pytest.raises(ValueError, match="must be integers"):
        engine.integers(1.5, n=2)


def test_distribution(engine_class: type[engines.Engine]) -> None:
    sample = engine_class(d=50, seed=12).random(1024)
    np.testing.assert_allclose(np.mean(sample, axis=0), np.repeat(0.5, 50), atol=1e-2)
    np.testing.assert_allclose(np.percentile(sample, 25, axis=0), np.repeat(0.25, 50), atol=1e-2)
    np.testing.assert_allclose(np.percentile(sample, 75, axis=0), np.repeat(0.75, 50), atol=1e-2)


def test_discrepancy_and_scale_take_the_output(engine_class: type[engines.Engine]) -> None:
    sample = engine_class(d=2, seed=7).random(1024)
    ours = qmc.discrepancy(sample)
    random = qmc.discrepancy(np.random.default_rng(7).random((1024, 2)))
    # Stratified at every power of 4: far below independent uniform points (about 1e-4 for 1024 of them).
    assert 0 < ours < random / 10
    more = engine_class(d=2, seed=7)
    more.fast_forward(1024)
    extra = more.random(1)
    updated = qmc.update_discrepancy(extra[0], sample, qmc.discrepancy(sample, iterative=True))
    assert updated == pytest.approx(qmc.discrepancy(np.concatenate([sample, extra])), rel=1e-9)
    scaled = qmc.scale(sample, l_bounds=[-2, 10], u_bounds=[3, 12])
    assert np.all(scaled[:, 0] >= -2) and np.all(scaled[:, 0] < 3)
    assert np.all(scaled[:, 1] >= 10) and np.all(scaled[:, 1] < 12)
    np.testing.assert_allclose(qmc.scale(scaled, [-2, 10], [3, 12], reverse=True), sample, atol=1e-14)


def test_qmc_quad_makes_independent_copies(engine_class: type[engines.Engine]) -> None:
    from scipy.integrate import qmc_quad

    result = qmc_quad(lambda x: x[0] * x[1], [0, 0], [1, 1], qrng=engine_class(d=2, seed=3), n_points=1024)
    assert result.integral == pytest.approx(0.25, abs=1e-4)
    assert 0 < result.standard_error < 1e-4


# --- the ends of the ranges ------------------------------------------------------------------------------------


def test_the_end_of_the_index_space(engine_class: type[engines.Engine]) -> None:
    engine = engine_class(d=3, seed=2**64 - 1)
    engine.fast_forward(END - 3)
    last = engine.random(3)
    assert np.array_equal(last, window(engine_class.algorithm, 2**64 - 1, END - 3, 3, 3))
    assert engine.num_generated == END
    assert engine.random(0).shape == (0, 3)
    with pytest.raises(ValueError, match=r"random: 1 samples from sample 4294967296 pass the end.*0 are left"):
        engine.random(1)
    with pytest.raises(ValueError, match=r"fast_forward: 1 samples .* 0 are left"):
        engine.fast_forward(1)
    assert engine.num_generated == END
    engine.reset().fast_forward(END - 2)
    with pytest.raises(ValueError, match=r"2 are left"):
        engine.random(3)
    with pytest.raises(ValueError, match=r"2 are left"):
        engine.integers(4, n=3)
    assert engine.num_generated == END - 2
    assert engine.random(2).shape == (2, 3)
    with pytest.raises(ValueError, match=r"fast_forward: 4294967297 samples"):
        engine_class(d=2, seed=1).fast_forward(END + 1)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"d": 0, "seed": 1}, ValueError, r"d must be 1\.\.128 coordinates .* got 0"),
        ({"d": 129, "seed": 1}, ValueError, r"d must be 1\.\.128 .* got 129"),
        ({"d": -1, "seed": 1}, ValueError, r"d must be an integer >= 0; got -1"),
        ({"d": 2.0, "seed": 1}, TypeError, r"d must be an integer"),
        ({"d": True, "seed": 1}, TypeError, r"d must be an integer >= 0, not a bool"),
        ({"d": 2, "seed": -1}, ValueError, r"seed must be an integer in 0\.\.2\^64-1 .* got -1"),
        ({"d": 2, "seed": 2**64}, ValueError, r"seed must be an integer in 0\.\.2\^64-1 .* got 18446744073709551616"),
        ({"d": 2, "seed": 1.5}, TypeError, r"seed must be an integer .* got float"),
        ({"d": 2, "seed": True}, TypeError, r"seed must be an integer .* got bool"),
        ({"d": 2, "seed": 1, "rng": 2}, TypeError, r"give seed or rng, not both"),
        ({"d": 2, "seed": 1, "backend": "gpu"}, ValueError, r"backend must be one of cpu-reference, cpu, vulkan, auto"),
    ],
)
def test_bad_arguments_are_named(
    engine_class: type[engines.Engine], kwargs: dict[str, object], error: type[Exception], message: str
) -> None:
    with pytest.raises(error, match=message):
        engine_class(**kwargs)


def test_bad_counts_are_named(engine_class: type[engines.Engine]) -> None:
    engine = engine_class(d=2, seed=1)
    with pytest.raises(ValueError, match=r"n must be an integer >= 0; got -1"):
        engine.random(-1)
    with pytest.raises(TypeError, match=r"n must be an integer >= 0; got 2\.5"):
        engine.random(2.5)
    with pytest.raises(ValueError, match=r"n must be an integer >= 0; got -3"):
        engine.fast_forward(-3)
    assert engine.num_generated == 0
    assert engine.random(np.int64(3)).shape == (3, 2)
    assert "seed=1" in repr(engine) and "at sample 3" in repr(engine)


def test_the_readme_example_runs() -> None:
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    section = text[text.index("\n### As scipy.stats.qmc engines\n") :]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    code = code.replace("qmc.discrepancy(sample)", "print(qmc.discrepancy(sample))", 1)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert float(out.stdout.split()[0]) == pytest.approx(7.6e-07, rel=0.01)
