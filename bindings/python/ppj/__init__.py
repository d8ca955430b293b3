"""ppj: progressive jittered (pj-1) 2D sample sequences, exact and reproducible.

Sample i of the sequence `seed` is a pure function of (seed, i): every backend (cpu-reference,
cpu, vulkan), window, thread count and machine gives the same bits.

>>> import ppj
>>> ppj.generate(4, seed=7).shape
(4, 2)

The same samples inside a shader: ``ppj.shader_include_dir()`` is the directory to give
glslang (``-I``) for ``#include "ppj/pj1.glsl"``.
"""

from ppj._core import ALGORITHM, BackendUnavailableError, __version__, backends, generate, generate_many
from ppj._shaders import shader_include_dir

__all__ = [
    "ALGORITHM",
    "BackendUnavailableError",
    "__version__",
    "backends",
    "generate",
    "generate_many",
    "shader_include_dir",
]
