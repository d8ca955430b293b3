"""Where the installed package keeps ppj's shader definitions (core/shaders/*.glsl)."""

from __future__ import annotations

import sys
from pathlib import Path

_FILES = ("pj1.glsl", "owen.glsl", "pmj02.glsl", "padding.glsl", "sobol.glsl", "frame.glsl", "float.glsl")


def shader_include_dir() -> str:
    """The directory to give glslang (``-I``) so that a shader can ``#include "ppj/pj1.glsl"``.

    It holds ``ppj/pj1.glsl``, ``ppj/pmj02.glsl``, ``ppj/padding.glsl``, ``ppj/sobol.glsl``,
    ``ppj/owen.glsl``, ``ppj/frame.glsl`` (a frame's index map) and ``ppj/float.glsl``: the definitions
    every backend compiles, includable on their own (with ``GL_GOOGLE_include_directive``).
    ``pj1_sample(pj1_key(seed_lo, seed_hi), index)`` in a shader gives the bits of
    ``ppj.generate(..., dtype="uint32")``.

    >>> import ppj, pathlib
    >>> (pathlib.Path(ppj.shader_include_dir()) / "ppj" / "pj1.glsl").is_file()
    True
    """
    looked = []
    for location in sys.modules[__package__].__path__:  # the package's own folders, without importing it back
        include = Path(location) / "include"
        if all((include / "ppj" / name).is_file() for name in _FILES):
            return str(include)
        looked.append(str(include))
    raise FileNotFoundError(
        "ppj's shader definitions (ppj/*.glsl) are not installed with this package; looked in "
        + ", ".join(looked)
        + " (install ppj with pip, which puts them in ppj/include/ppj)"
    )
