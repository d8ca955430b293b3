"""Type stubs of ppj._core, the compiled core of ppj."""

from typing import Literal, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str
ALGORITHM: str
ALGORITHMS: tuple[str, ...]
#: Sample indices run over 0 <= index < INDEX_SPACE (2^32): offset + count <= INDEX_SPACE.
INDEX_SPACE: int
#: The largest seed, 2^64 - 1.
MAX_SEED: int
#: The output types: ("float32", "float64", "uint32").
DTYPES: tuple[str, ...]
#: The backend names: ("cpu-reference", "cpu", "vulkan", "auto").
BACKENDS: tuple[str, ...]
#: The most pairs per sample (dimensions=1..MAX_DIMENSIONS).
MAX_DIMENSIONS: int

DTypeName = Literal["float32", "float64", "uint32"]
BackendName = Literal["auto", "cpu", "cpu-reference", "vulkan"]
AlgorithmName = Literal["pj-1", "pmj02-1", "sobol-1"]
_Int = int | np.integer
# The three names, or whatever numpy.dtype() takes for one of them ("f4", "double", np.uint32, float).
_DType = DTypeName | str | type[np.float32] | type[np.float64] | type[np.uint32] | type[float] | np.dtype
_Samples = npt.NDArray[np.float32 | np.float64 | np.uint32]

class BackendInfo(TypedDict):
    """One entry of backends()."""

    name: str
    available: bool
    device: str | None
    reason: str | None

class BackendUnavailableError(RuntimeError):
    """A named backend cannot run here (no Vulkan driver or device, or a build without it)."""

def generate(
    count: _Int,
    seed: _Int = 0,
    *,
    offset: _Int = 0,
    dtype: _DType = "float32",
    backend: BackendName | str = "auto",
    algorithm: AlgorithmName | str = "pj-1",
    dimensions: _Int | None = None,
    out: _Samples | None = None,
) -> _Samples:
    """Samples [offset, offset + count) of the sequence `seed` of `algorithm`, shape (count, 2).

    With dimensions=D (1..64): D decorrelated pairs per sample, shape (count, D, 2). count and seed
    may be positional; the rest are keyword-only. The first vulkan call of a process opens the device
    and builds its pipelines (about 0.1 s with a warm shader cache, 0.3 s cold, on lavapipe).
    """

def generate_many(
    count: _Int,
    seeds: npt.ArrayLike,
    *,
    offset: _Int = 0,
    dtype: _DType = "float32",
    backend: BackendName | str = "auto",
    algorithm: AlgorithmName | str = "pj-1",
    dimensions: _Int | None = None,
    out: _Samples | None = None,
) -> _Samples:
    """Samples [offset, offset + count) of every seed: shape (len(seeds), count, 2), or (len(seeds), count, D, 2)."""

def generate_frame(
    spp: _Int,
    seed: _Int = 0,
    *,
    width: _Int,
    height: _Int,
    tile: tuple[_Int, _Int, _Int, _Int] | None = None,
    algorithm: AlgorithmName | str = "pmj02-1",
    dimensions: _Int | None = None,
    dtype: _DType = "float32",
    backend: BackendName | str = "auto",
    out: _Samples | None = None,
) -> _Samples:
    """A frame's samples, shape (h, w, spp, 2) or (h, w, spp, D, 2) for the tile (x0, y0, w, h) (None: all).

    Every pixel takes spp samples of the one sequence `seed` at a block of indices chosen by a keyed nested
    scramble of its Morton index (docs/ALGORITHM.md, "Frames"); a tile is the crop of the whole frame.
    """

def backends() -> list[BackendInfo]:
    """The backends, their availability and devices (opens the Vulkan device if not open)."""

def _resolve(backend: BackendName | str, count: _Int) -> str:
    """The name of the backend that serves `count` samples of one seed given `backend` (auto picks by size)."""
