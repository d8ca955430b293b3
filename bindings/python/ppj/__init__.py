"""ppj: progressive jittered (pj-1) 2D sample sequences, exact and reproducible.

Sample i of the sequence `seed` is a pure function of (seed, i): every backend (cpu-reference,
cpu, vulkan), window, thread count and machine gives the same bits.

>>> import ppj
>>> ppj.generate(4, seed=7).shape
(4, 2)
"""

from ppj._core import (
    ALGORITHM,
    BACKENDS,
    DTYPES,
    INDEX_SPACE,
    MAX_SEED,
    BackendUnavailableError,
    __version__,
    backends,
    generate,
    generate_many,
)

__all__ = [
    "ALGORITHM",
    "BACKENDS",
    "DTYPES",
    "INDEX_SPACE",
    "MAX_SEED",
    "BackendUnavailableError",
    "__version__",
    "backends",
    "generate",
    "generate_many",
]
