"""Frames through the package (ppj.generate_frame): the doc's vectors against the prose reimplementation
(frame_reference.py), every backend, algorithm, dtype and dimensions equal to generate at the mapped
indices, tiles equal crops, out=, the extremes of the index space, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from doc_tables import load_table
from frame_reference import frame_index

import ppj

MAX_SEED = (1 << 64) - 1


def indices(seed: int, width: int, height: int, spp: int, tile: tuple[int, int, int, int]) -> np.ndarray:
    """The mapped indices of the tile, shape (h, w, spp), from the prose reimplementation."""
    x0, y0, w, h = tile
    return np.array(
        [
            [[frame_index(seed, width, height, spp, x, y, s) for s in range(spp)] for x in range(x0, x0 + w)]
            for y in range(y0, y0 + h)
        ],
        dtype=np.int64,
    ).reshape(h, w, spp)


def test_documented_map_vectors() -> None:
    rows = load_table("frame-vectors", 8)
    assert len(rows) >= 8
    for seed, width, height, spp, x, y, s, index in rows:
        assert frame_index(int(seed), int(width), int(height), int(spp), int(x), int(y), int(s)) == int(index), seed


def test_documented_samples(backend) -> None:
    for row in load_table("frame-samples", 11):
        algorithm, dims, pair, seed, width, height, spp, x, y, s, want = row
        dimensions = int(dims) or None
        got = ppj.generate_frame(
            int(spp),
            int(seed),
            width=int(width),
            height=int(height),
            tile=(int(x), int(y), 1, 1),
            algorithm=algorithm,
            dimensions=dimensions,
            dtype="uint32",
            backend=backend,
        )
        value = got[0, 0, int(s), int(pair)] if dimensions else got[0, 0, int(s)]
        assert f"0x{int(value[0]):08x} 0x{int(value[1]):08x}" == want, row


CASES = [
    (0, 1, 1, 1, None),
    (MAX_SEED, 5, 3, 3, 2),
    (7, 16, 16, 4, None),
    (8, 13, 9, 2, 3),
    (9, 4, 7, 16, 1),
]


@pytest.mark.parametrize("algorithm", ["pj-1", "pmj02-1", "sobol-1"])
@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_frame_is_generate_at_the_mapped_indices(backend, algorithm, dtype) -> None:
    for seed, width, height, spp, dimensions in CASES:
        frame = ppj.generate_frame(
            spp,
            seed,
            width=width,
            height=height,
            algorithm=algorithm,
            dimensions=dimensions,
            dtype=dtype,
            backend=backend,
        )
        assert frame.shape == (height, width, spp) + ((dimensions,) if dimensions else ()) + (2,)
        assert frame.dtype == np.dtype(dtype)
        where = indices(seed, width, height, spp, (0, 0, width, height))
        sequence = ppj.generate(
            int(where.max()) + 1, seed, algorithm=algorithm, dimensions=dimensions, dtype=dtype, backend="cpu-reference"
        )
        assert np.array_equal(frame, sequence[where]), (seed, width, height, spp, dimensions)


@pytest.mark.parametrize("algorithm", ["pj-1", "pmj02-1", "sobol-1"])
def test_tiles_are_crops(backend, algorithm) -> None:
    whole = ppj.generate_frame(3, 5, width=23, height=17, algorithm=algorithm, dimensions=2, backend=backend)
    for x0, y0, w, h in [(0, 0, 23, 17), (0, 0, 1, 1), (22, 16, 1, 1), (3, 5, 8, 4), (16, 0, 7, 17)]:
        tile = ppj.generate_frame(
            3, 5, width=23, height=17, tile=(x0, y0, w, h), algorithm=algorithm, dimensions=2, backend=backend
        )
        assert np.array_equal(tile, whole[y0 : y0 + h, x0 : x0 + w]), (x0, y0, w, h)


def test_the_end_of_the_index_space(backend) -> None:
    # 65536 x 2 at one sample: the Morton square is 4^16 blocks, the whole index space.
    tile = (65530, 0, 6, 2)
    got = ppj.generate_frame(1, 3, width=65536, height=2, tile=tile, dimensions=2, dtype="uint32", backend=backend)
    where = indices(3, 65536, 2, 1, tile)
    for (y, x, s), index in np.ndenumerate(where):
        want = ppj.generate(1, 3, offset=int(index), algorithm="pmj02-1", dimensions=2, dtype="uint32")
        assert np.array_equal(got[y, x, s], want[0])
    # 256 x 256 at 2^16 samples: 4^8 x 2^16 = 2^32.
    corner = ppj.generate_frame(
        1 << 16, 4, width=256, height=256, tile=(255, 255, 1, 1), dtype="uint32", backend=backend
    )
    first = frame_index(4, 256, 256, 1 << 16, 255, 255, 0)
    want = ppj.generate(1 << 16, 4, offset=first, algorithm="pmj02-1", dtype="uint32")
    assert np.array_equal(corner[0, 0], want)


def test_defaults_and_out() -> None:
    frame = ppj.generate_frame(4, width=8, height=8)
    assert frame.dtype == np.float32 and frame.shape == (8, 8, 4, 2)
    pmj = ppj.generate_frame(4, 0, width=8, height=8, algorithm="pmj02-1")
    assert np.array_equal(frame, pmj), "the default algorithm of frames is pmj02-1"
    assert float(frame.max()) < 1.0 and float(frame.min()) >= 0.0
    out = np.empty((2, 3, 4, 5, 2), dtype=np.float64)
    back = ppj.generate_frame(4, 9, width=8, height=8, tile=(1, 2, 3, 2), dimensions=5, dtype="float64", out=out)
    assert back is out
    assert np.array_equal(out, ppj.generate_frame(4, 9, width=8, height=8, dimensions=5, dtype="f8")[2:4, 1:4])
    empty = ppj.generate_frame(0, 1, width=3, height=2)
    assert empty.shape == (2, 3, 0, 2)
    assert ppj.generate_frame(np.uint8(2), np.uint64(MAX_SEED), width=np.int32(4), height=4).shape == (4, 4, 2, 2)


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"width": 0, "height": 4}, ValueError, "width and height must be at least 1; got 0 x 4"),
        ({"width": 65537, "height": 1}, ValueError, "width and height may be at most 65536"),
        ({"width": 1920, "height": 1080, "spp": 1025}, ValueError, "spp may be at most 1024"),
        ({"width": 256, "height": 256, "spp": 65537}, ValueError, "more than the index space 2^32"),
        ({"width": 8, "height": 8, "tile": (0, 0, 0, 8)}, ValueError, "tile width and height must be at least 1"),
        ({"width": 8, "height": 8, "tile": (4, 0, 5, 8)}, ValueError, "x0 4 + width 5"),
        ({"width": 8, "height": 8, "tile": (0, 8, 1, 1)}, ValueError, "tile y0 + height must be at most"),
        ({"width": 8, "height": 8, "tile": (0, 0, 1)}, ValueError, "got 3 items"),
        ({"width": 8, "height": 8, "tile": (0, -1, 1, 1)}, ValueError, "tile[1] must be in 0.."),
        ({"width": 8, "height": 8, "tile": 5}, TypeError, "tile must be None or a sequence of 4 integers"),
        ({"width": 8, "height": 8, "tile": (0, 0, 1.5, 1)}, TypeError, "tile[2] must be an integer"),
        ({"width": 8}, TypeError, "missing required keyword-only argument: 'height'"),
        ({"height": 8}, TypeError, "missing required keyword-only argument: 'width'"),
        ({"width": 8.0, "height": 8}, TypeError, "width must be an integer"),
        ({"width": True, "height": 8}, TypeError, "not bool"),
        ({"width": -1, "height": 8}, ValueError, "width must be in 0.."),
        ({"width": 8, "height": 8, "dimensions": 65}, ValueError, "dimensions must be in 1..64"),
        ({"width": 8, "height": 8, "algorithm": "pj-9"}, ValueError, "algorithm must be one of"),
        ({"width": 8, "height": 8, "dtype": "int8"}, ValueError, "dtype must be one of"),
        ({"width": 8, "height": 8, "backend": "gpu"}, ValueError, "backend must be one of"),
        ({"width": 8, "height": 8, "spp": -1}, ValueError, "spp must be in 0.."),
        ({"width": 8, "height": 8, "seed": 1 << 64}, ValueError, "seed must be in 0.."),
        (
            {"width": 8, "height": 8, "out": np.empty((8, 8, 2, 2), np.float64)},
            ValueError,
            "out must have dtype float32",
        ),
        (
            {"width": 8, "height": 8, "out": np.empty((8, 8, 3, 2), np.float32)},
            ValueError,
            "(h, w, spp, 2) = (8, 8, 2, 2)",
        ),
        ({"width": 8, "height": 8, "out": [1]}, TypeError, "out must be a numpy.ndarray"),
    ],
)
def test_bad_input_is_refused_clearly(kwargs, error, words) -> None:
    args = {"spp": 2, "seed": 1} | kwargs
    spp = args.pop("spp")
    seed = args.pop("seed")
    with pytest.raises(error) as caught:
        ppj.generate_frame(spp, seed, **args)
    assert words in str(caught.value)


def test_positional_arguments_stop_at_seed() -> None:
    with pytest.raises(TypeError):
        ppj.generate_frame(2, 1, 8, width=8, height=8)  # type: ignore[misc]
