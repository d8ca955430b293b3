"""``ppj frame SPP --width W --height H``: a frame's samples (ppj.generate_frame) to a file or standard output.

The formats are those of ``ppj generate``: .npy (the array, shape (h, w, spp, 2) or (h, w, spp, D, 2)), .bin (the
same array's bytes, little-endian, C order), .csv and .json. CSV has one line per sample, pixels in C order (row y0
first, x from x0 to x0 + w - 1 along it, then the pixel's samples s = 0..spp-1): the columns px, py (the pixel in
the frame), s, then x, y (x0, y0, x1, y1, ... with --dimensions). JSON holds the request and "samples", the array
as nested lists of the same shape. Numbers are the shortest text that parses back to the same value.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Iterator
from typing import IO, Any

import ppj
from ppj.integers import IntegerError, parse_decimal

# Samples converted to text at a time: bounds the memory of a large CSV or JSON output.
TEXT_CHUNK = 1 << 16


def add_parser(commands: Any, run: Callable[[argparse.Namespace], int], formats: tuple[str, ...]) -> None:
    frame = commands.add_parser("frame", help="write a frame's samples (every pixel's) to a file or standard output")
    frame.add_argument("spp", metavar="SPP", help="samples per pixel, 0..2^32")
    frame.add_argument("--width", "-W", required=True, help="the frame's width in pixels, >= 1")
    frame.add_argument("--height", "-H", required=True, help="the frame's height in pixels, >= 1")
    frame.add_argument("--tile", "-t", nargs=4, metavar=("X0", "Y0", "W", "H"), help="a tile of it (default: all)")
    frame.add_argument("--seed", "-s", default="0", help="the frame's sequence, 0..2^64-1 (default 0)")
    frame.add_argument("--dtype", "-d", choices=ppj.DTYPES, default="float32", help="element type (default float32)")
    frame.add_argument("--backend", "-b", choices=sorted(ppj.BACKENDS), default="auto", help="backend (default auto)")
    frame.add_argument(
        "--algorithm", "-a", choices=ppj.ALGORITHMS, default="pmj02-1", help="the sequence (default pmj02-1)"
    )
    frame.add_argument("--dimensions", "-D", metavar="D", help=f"D pairs per sample, 1..{ppj.MAX_DIMENSIONS}")
    frame.add_argument("--output", "-o", metavar="FILE", help="FILE.npy, .bin, .csv or .json (default: CSV out)")
    frame.add_argument("--format", "-f", choices=formats, help="the format, whatever the suffix")
    frame.set_defaults(
        run=run,
        integers=[
            ("spp", "SPP", 0, ppj.INDEX_SPACE),
            ("width", "--width", 0, 1 << 62),
            ("height", "--height", 0, 1 << 62),
            ("seed", "--seed", 0, ppj.MAX_SEED),
            ("dimensions", "--dimensions", 1, ppj.MAX_DIMENSIONS),
        ],
    )


def make(args: argparse.Namespace, tile: tuple[int, int, int, int] | None) -> Any:
    return ppj.generate_frame(
        args.spp,
        args.seed,
        width=args.width,
        height=args.height,
        tile=tile,
        algorithm=args.algorithm,
        dimensions=args.dimensions,
        dtype=args.dtype,
        backend=args.backend,
    )


def _csv_chunks(frame: Any, tile: tuple[int, int, int, int]) -> Iterator[str]:
    import numpy as np

    x0, y0, w, h = tile
    spp = frame.shape[2]
    rows = frame.reshape(h * w * spp, -1)  # each sample's coordinates, pairs side by side
    for start in range(0, len(rows), TEXT_CHUNK):
        index = np.arange(start, min(start + TEXT_CHUNK, len(rows)))
        pixel, s = np.divmod(index, max(spp, 1))
        px, py = x0 + pixel % w, y0 + pixel // w
        values = rows[start : start + TEXT_CHUNK].astype(str).tolist()
        yield "".join(f"{a},{b},{c}," + ",".join(v) + "\n" for a, b, c, v in zip(px, py, s, values, strict=True))


def write_csv(frame: Any, tile: tuple[int, int, int, int], stream: IO[str]) -> None:
    pairs = frame.shape[3] if frame.ndim == 5 else 0
    columns = ",".join(f"x{d},y{d}" for d in range(pairs)) if pairs else "x,y"
    stream.write(f"px,py,s,{columns}\n")
    for text in _csv_chunks(frame, tile):
        stream.write(text)


def write_json(frame: Any, args: argparse.Namespace, tile: tuple[int, int, int, int], stream: IO[str]) -> None:
    head: dict[str, Any] = {"algorithm": args.algorithm, "seed": args.seed, "width": args.width}
    head |= {"height": args.height, "spp": args.spp, "tile": list(tile)}
    if args.dimensions is not None:
        head["dimensions"] = args.dimensions
    head["dtype"] = args.dtype
    stream.write(json.dumps(head)[:-1] + ', "samples": ')
    # Nested lists of the array's shape; str() of each number is its shortest round-trip text.
    text = json.dumps(frame.astype(str).tolist()).replace('"', "")
    stream.write(text + "}\n")


def run(args: argparse.Namespace, fmt_of: Callable[[str, str | None], str], error: Callable[[str], Exception]) -> int:
    import numpy as np

    tile: tuple[int, int, int, int] | None = None
    if args.tile is not None:
        try:
            x0, y0, w, h = (parse_decimal(v, "--tile", 1 << 62, 0) for v in args.tile)
        except IntegerError as bad:
            raise error(str(bad)) from None
        tile = (x0, y0, w, h)
    try:
        frame = make(args, tile)
    except ValueError as bad:
        raise error(str(bad)) from None
    whole = (0, 0, args.width, args.height) if tile is None else tile
    to_stdout = args.output is None or args.output == "-"
    fmt = (args.format or "csv") if to_stdout else fmt_of(args.output, args.format)
    if to_stdout and fmt in ("npy", "bin") and sys.stdout.isatty():
        raise error(f"refusing to write {fmt} (binary) to a terminal: use -o FILE or a pipe")
    if fmt in ("npy", "bin"):
        binary = sys.stdout.buffer if to_stdout else open(args.output, "wb")  # noqa: SIM115
        try:
            if fmt == "npy":
                np.save(binary, frame, allow_pickle=False)
            else:
                binary.write(frame.astype(frame.dtype.newbyteorder("<"), copy=False).tobytes())
        finally:
            binary.flush()
            if not to_stdout:
                binary.close()
        return 0
    text = sys.stdout if to_stdout else open(args.output, "w", encoding="utf-8", newline="\n")  # noqa: SIM115
    try:
        if fmt == "csv":
            write_csv(frame, whole, text)
        else:
            write_json(frame, args, whole, text)
    finally:
        text.flush()
        if not to_stdout:
            text.close()
    return 0
