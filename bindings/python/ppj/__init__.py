"""ppj: progressive sample sequences (pj-1, pmj02-1, sobol-1), exact and reproducible.

Sample i of the sequence `seed` of an algorithm is a pure function of (algorithm, seed, i): every
backend (cpu-reference, cpu, vulkan), window, thread count and machine gives the same bits.
`dimensions=D` gives D decorrelated pairs per sample (sobol-1: pairs 2k and 2k + 1 one 4D point).
``generate_frame`` gives every pixel of an image its samples of one sequence, the error of neighbouring
pixels spread as blue noise.

>>> import ppj
>>> ppj.generate(4, seed=7).shape
(4, 2)
>>> ppj.ALGORITHMS
('pj-1', 'pmj02-1', 'sobol-1')

The same sequences as ``scipy.stats.qmc`` engines: ``ppj.qmc`` (``PJ1``, ``PMJ02``, ``Sobol1``; the ``qmc``
extra, scipy is imported only there).

The same samples inside a shader: ``ppj.shader_include_dir()`` is the directory to give
glslang (``-I``) for ``#include "ppj/pj1.glsl"``.
"""

from ppj._core import (
    ALGORITHM,
    ALGORITHMS,
    BACKENDS,
    DTYPES,
    INDEX_SPACE,
    MAX_DIMENSIONS,
    MAX_SEED,
    BackendUnavailableError,
    __version__,
    backends,
    generate,
    generate_frame,
    generate_many,
)
from ppj._shaders import shader_include_dir

__all__ = [
    "ALGORITHM",
    "ALGORITHMS",
    "BACKENDS",
    "DTYPES",
    "INDEX_SPACE",
    "MAX_DIMENSIONS",
    "MAX_SEED",
    "BackendUnavailableError",
    "__version__",
    "backends",
    "generate",
    "generate_frame",
    "generate_many",
    "shader_include_dir",
]
