"""ppj's sequences as ``scipy.stats.qmc`` engines: one engine per algorithm, for code written against scipy.

>>> from scipy.stats import qmc
>>> import ppj.qmc
>>> engine = ppj.qmc.PMJ02(d=2, seed=7)
>>> sample = engine.random(1024)           # samples 0..1023 of the sequence 7, float64 in [0, 1)
>>> more = engine.random(1024)             # samples 1024..2047: draws continue the sequence
>>> float(qmc.discrepancy(sample)) < 1e-4
True

Each engine is a subclass of ``scipy.stats.qmc.QMCEngine`` and behaves as scipy documents its engines:

- ``d`` counts coordinates. Coordinates come in pairs: d = 2 is the sequence itself, d = 4 two decorrelated pairs
  (``ppj.generate(..., dimensions=2)``; for sobol-1 one 4D domain), and an odd d is the first d coordinates of
  ceil(d / 2) pairs (d = 3: both coordinates of pair 0, the first of pair 1). 1 <= d <= 128 (``MAXDIM``, 2 x 64 pairs).
- ``random(n)`` returns the next n samples: consecutive draws are, bit for bit, one larger window of
  ``ppj.generate(count, seed, offset=..., algorithm=..., dtype="float64")``. Drawing past the end of the index space
  (2^32 samples per seed, ``ppj.INDEX_SPACE``) is a ValueError naming how many are left.
- ``reset()`` returns to sample 0 of the same sequence; ``fast_forward(n)`` skips n samples without making them;
  ``integers(l_bounds, u_bounds=..., n=..., endpoint=...)`` is scipy's mapping floor(sample * (u - l) + l) of the
  next n samples.
- ``seed``: an integer (0 .. 2^64 - 1) is the sequence's own seed, so ``PJ1(d=2, seed=7).random(n)`` equals
  ``ppj.generate(n, 7, dtype="float64")``. A ``numpy.random.Generator`` or None (as ``seed`` or ``rng``) draws a
  64-bit seed, as scipy's engines draw their scrambling: from a child spawned off the Generator (which is not
  advanced), or from fresh operating-system entropy for None. The drawn seed is ``engine.seed``.
- scipy's ``optimization`` (random-cd, lloyd) is not offered: it moves the points after drawing them, and the draws
  would no longer be the sequence.
- ``backend`` picks the ppj backend ("auto" by default); every backend gives the same bits. ``workers`` is accepted
  and ignored (ppj uses its own threads), as scipy's engines other than Halton do.

scipy is an optional dependency of ppj: ``pip install 'ppj[qmc]'``. ``import ppj`` never imports scipy.
"""

from __future__ import annotations

import operator
from typing import TYPE_CHECKING, Any, ClassVar, cast

import numpy as np

import ppj

try:
    from scipy.stats import qmc as _scipy_qmc
except ImportError as error:  # pragma: no cover - exercised by a subprocess test without scipy on the path
    raise ImportError(
        "ppj.qmc needs scipy (scipy.stats.qmc), which is not installed: install ppj's 'qmc' extra, "
        "pip install 'ppj[qmc]' (or pip install scipy)"
    ) from error

if TYPE_CHECKING:
    import optype.numpy as onp

    # scipy-stubs make QMCEngine generic in the sample type; at run time it is a plain class.
    _QMCEngine = _scipy_qmc.QMCEngine[np.float64]
else:
    _QMCEngine = _scipy_qmc.QMCEngine

#: One row per algorithm: (algorithm, the engine's class name, what one domain of coordinates is). An engine exists
#: for every row whose algorithm this build of ppj has (ppj.ALGORITHMS); an algorithm needs only its row here.
ENGINE_TABLE: tuple[tuple[str, str, str], ...] = (
    ("pj-1", "PJ1", "progressive jittered pairs (pj-1): each pair of coordinates a 2D sequence"),
    ("pmj02-1", "PMJ02", "progressive multi-jittered (0,2) pairs (pmj02-1): each pair a (0,2)-sequence in base 2"),
    ("sobol-1", "Sobol1", "Owen-scrambled Sobol' 4D domains (sobol-1): each two pairs one 4D domain"),
)

#: The most coordinates an engine draws: two per pair, ppj.MAX_DIMENSIONS pairs.
MAXDIM = 2 * ppj.MAX_DIMENSIONS


def _count(value: object, what: str) -> int:
    """A non-negative Python int from an int or numpy integer (not bool); TypeError or ValueError naming `what`."""
    if isinstance(value, bool | np.bool_):
        raise TypeError(f"{what} must be an integer >= 0, not a bool; got {value!r}")
    try:
        number = operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise TypeError(f"{what} must be an integer >= 0; got {value!r} ({type(value).__name__})") from None
    if number < 0:
        raise ValueError(f"{what} must be an integer >= 0; got {number}")
    return number


def _dimension(d: object) -> int:
    number = _count(d, "d")
    if not 1 <= number <= MAXDIM:
        raise ValueError(
            f"d must be 1..{MAXDIM} coordinates (2 per pair, at most {ppj.MAX_DIMENSIONS} pairs); got {number}"
        )
    return number


class Engine(_QMCEngine):
    """A ppj sequence as a ``scipy.stats.qmc`` engine; the subclasses (PJ1, PMJ02, ...) fix the algorithm."""

    #: The ppj algorithm of the engine (a subclass sets it).
    algorithm: ClassVar[str]
    MAXDIM: ClassVar[int] = MAXDIM

    def __init__(
        self,
        d: int | np.integer[Any],
        *,
        seed: int | np.integer[Any] | np.random.Generator | None = None,
        rng: int | np.integer[Any] | np.random.Generator | None = None,
        backend: str = "auto",
    ) -> None:
        if type(self) is Engine:
            raise TypeError("ppj.qmc.Engine is the base class: use an engine of an algorithm, e.g. ppj.qmc.PJ1")
        if seed is not None and rng is not None:
            raise TypeError(f"{type(self).__name__}: give seed or rng, not both")
        source = seed if seed is not None else rng
        coordinates = _dimension(d)
        if not isinstance(backend, str) or backend not in ppj.BACKENDS:
            raise ValueError(f"backend must be one of {', '.join(ppj.BACKENDS)}; got {backend!r}")
        is_integer = not isinstance(source, bool | np.bool_) and isinstance(source, int | np.integer)
        if is_integer:
            sequence_seed = operator.index(source)  # type: ignore[arg-type]
            if not 0 <= sequence_seed <= ppj.MAX_SEED:
                raise ValueError(f"seed must be an integer in 0..2^64-1 (ppj.MAX_SEED); got {sequence_seed}")
            # scipy's own state (self.rng) follows the integer too, so reset() and copies stay reproducible.
            super()._initialize(coordinates, rng=np.random.default_rng(sequence_seed))
        elif source is None or isinstance(source, np.random.Generator):
            super()._initialize(coordinates, rng=source)
            sequence_seed = int(self.rng.integers(0, 2**64, dtype=np.uint64))
        else:
            raise TypeError(
                "seed must be an integer 0..2^64-1 (the sequence's seed), a numpy.random.Generator or None; "
                f"got {type(source).__name__}"
            )
        #: The ppj sequence the engine draws from (given, or drawn from the Generator).
        self.seed: int = sequence_seed
        #: The ppj backend that makes the samples.
        self.backend: str = backend
        self._pairs = (coordinates + 1) // 2
        # scipy.integrate.qmc_quad makes independent copies as type(engine)(seed=<child Generator>, **_init_quad).
        self._init_quad = {"d": coordinates, "backend": backend}

    def __repr__(self) -> str:
        return (
            f"ppj.qmc.{type(self).__name__}(d={self.d}, seed={self.seed}, backend={self.backend!r}) "
            f"at sample {self.num_generated}"
        )

    def _check_room(self, n: int, what: str) -> None:
        left = ppj.INDEX_SPACE - self.num_generated
        if n > left:
            raise ValueError(
                f"{type(self).__name__}.{what}: {n} samples from sample {self.num_generated} pass the end of the "
                f"index space (ppj.INDEX_SPACE = 2^32 samples per seed); {left} are left"
            )

    def _random(self, n: onp.ToJustInt = 1, *, workers: onp.ToJustInt = 1) -> onp.Array2D[np.float64]:
        count = _count(n, "n")
        self._check_room(count, "random")
        offset = self.num_generated
        if self.d == 2:
            rows = ppj.generate(count, self.seed, offset=offset, dtype="float64", algorithm=self.algorithm,
                                backend=self.backend)  # fmt: skip
            return cast("onp.Array2D[np.float64]", rows)
        rows = ppj.generate(count, self.seed, offset=offset, dtype="float64", algorithm=self.algorithm,
                            backend=self.backend, dimensions=self._pairs)  # fmt: skip
        flat = rows.reshape(count, 2 * self._pairs)
        if 2 * self._pairs != self.d:
            flat = np.ascontiguousarray(flat[:, : self.d])
        return cast("onp.Array2D[np.float64]", flat)

    def random(self, n: onp.ToJustInt = 1, *, workers: onp.ToJustInt = 1) -> onp.Array2D[np.float64]:
        """The next `n` samples, shape (n, d), float64 in [0, 1): samples [num_generated, num_generated + n)."""
        sample = self._random(n, workers=workers)
        self.num_generated += len(sample)
        return sample

    def reset(self) -> Engine:
        """Back to sample 0 of the same sequence (the same seed)."""
        super().reset()
        return self

    def fast_forward(self, n: onp.ToJustInt) -> Engine:
        """Skip the next `n` samples (none is made); a draw after it starts at sample num_generated + n."""
        count = _count(n, "n")
        self._check_room(count, "fast_forward")
        self.num_generated += count
        return self


def _engine_class(algorithm: str, name: str, about: str) -> type[Engine]:
    doc = (
        f"The {algorithm} sequence of ppj as a scipy.stats.qmc engine: {about}.\n\n"
        f"{name}(d, *, seed=None, rng=None, backend='auto'); see the module ppj.qmc for d, seed and the draws."
    )
    attributes = {"algorithm": algorithm, "__doc__": doc, "__module__": __name__, "__qualname__": name}
    return type(name, (Engine,), attributes)


#: algorithm -> its engine class, for the algorithms of this build (ppj.ALGORITHMS).
ENGINES: dict[str, type[Engine]] = {
    algorithm: _engine_class(algorithm, name, about)
    for algorithm, name, about in ENGINE_TABLE
    if algorithm in ppj.ALGORITHMS
}
globals().update({engine.__name__: engine for engine in ENGINES.values()})

__all__ = ["ENGINES", "ENGINE_TABLE", "MAXDIM", "Engine", *(engine.__name__ for engine in ENGINES.values())]
