"""The ``ppj`` command line: generate, info, plot, serve and bench.

``ppj generate COUNT [--seed S] [--offset K] [--dtype D] [--backend B] [--algorithm A] [--dimensions D]
[-o FILE]`` writes samples as .npy, .bin (little-endian rows), .csv or .json, chosen by the file's suffix
(or ``--format``), or CSV to standard output; ``ppj frame SPP --width W --height H [--tile X0 Y0 W H]`` a
frame's samples the same ways (_frame_cli.py). ``ppj info`` lists the algorithms, the backends and their
devices. ``ppj plot COUNT -o FILE.png`` draws the points, optionally over the 2^k x 2^k grid of the 4^k
cells. ``ppj serve``, ``ppj bench`` and any other command an installed package declares in the entry-point
group ``ppj.commands`` (pyproject.toml names ``ppj_service:main`` and ``ppj_bench:main``) hand their arguments to
that function: this module reads the names from the installed metadata and imports no package above it.

Integers are decimal digits only, as over HTTP (ppj.integers). Every error is one line on standard error and a
non-zero exit status.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import IO, Any, NoReturn

import ppj
from ppj import _frame_cli
from ppj.integers import IntegerError, parse_decimal

FORMATS = ("csv", "json", "npy", "bin")
# The core's names and bounds (ppj.DTYPES, ppj.BACKENDS, ...); backends listed a-z in --help.
DTYPES = ppj.DTYPES
BACKENDS = tuple(sorted(ppj.BACKENDS))
ALGORITHMS = ppj.ALGORITHMS
MAX_DIMENSIONS = ppj.MAX_DIMENSIONS
INDEX_SPACE = ppj.INDEX_SPACE
MAX_SEED = ppj.MAX_SEED
# Past this many points a scatter plot is a uniform grey and slow to draw.
PLOT_MAX_COUNT = 1 << 20
PLOT_MAX_GRID = 10
PLOT_MAX_SIZE = 8192

# The entry-point group of the commands handed to other packages, and the ones this project's pyproject declares
# (their help line, and the extra that installs what they need).
COMMAND_GROUP = "ppj.commands"
HANDED_COMMANDS = {"serve": "run the HTTP service", "bench": "run the benchmarks"}
OWN_COMMANDS = ("generate", "frame", "info", "plot")

# Exit statuses: 1 for a failure while running, 2 for a bad command line or argument.
EXIT_FAILURE = 1
EXIT_USAGE = 2


class CliError(Exception):
    """A failure to report as one line on standard error, with its exit status."""

    def __init__(self, message: str, status: int = EXIT_FAILURE) -> None:
        super().__init__(message)
        self.status = status


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line (no usage block), exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise CliError(f"{message} (see '{self.prog} --help')", EXIT_USAGE)


def _integers(args: argparse.Namespace) -> None:
    """Converts the integer arguments (kept as text by argparse) with the one grammar, in place."""
    for dest, name, low, high in args.integers:
        text = getattr(args, dest)
        if text is not None:
            try:
                setattr(args, dest, parse_decimal(text, name, high, low))
            except IntegerError as error:
                raise CliError(str(error), EXIT_USAGE) from None


def _format_of(path: str, fmt: str | None) -> str:
    if fmt is not None:
        return fmt
    suffix = os.path.splitext(path)[1].lower().lstrip(".")
    if suffix in FORMATS:
        return suffix
    raise CliError(
        f"cannot tell the format of {path!r} from its suffix: use .npy, .bin, .csv or .json, or --format",
        EXIT_USAGE,
    )


# Rows converted to text at a time: bounds the memory of a large CSV or JSON output.
TEXT_CHUNK = 1 << 16


def _text_rows(samples: Any, template: str, pair: str | None = None) -> Iterator[str]:
    """Chunks of rows as text, each number the shortest text that parses back to the same value.

    numpy's str() of a float32 or float64 is the shortest text that round-trips in that type
    (e.g. '0.1' for the float32 nearest 0.1); integers are exact anyway. Padded rows (count, D, 2)
    are D pairs each, every pair as `pair` (two {}), joined by commas into the one {} of `template`.
    """
    for start in range(0, len(samples), TEXT_CHUNK):
        block = samples[start : start + TEXT_CHUNK]
        if samples.ndim == 2:
            xs, ys = block[:, 0].astype(str).tolist(), block[:, 1].astype(str).tolist()
            yield "".join(template.format(x, y) for x, y in zip(xs, ys, strict=True))
        else:
            assert pair is not None
            rows = block.astype(str).tolist()
            yield "".join(template.format(",".join(pair.format(x, y) for x, y in row)) for row in rows)


def _write_csv(samples: Any, stream: IO[str]) -> None:
    if samples.ndim == 2:
        stream.write("x,y\n")
        rows = _text_rows(samples, "{},{}\n")
    else:  # x0,y0,x1,y1,...: one column pair per dimension
        stream.write(",".join(f"x{d},y{d}" for d in range(samples.shape[1])) + "\n")
        rows = _text_rows(samples, "{}\n", "{},{}")
    for text in rows:
        stream.write(text)


def _write_json(samples: Any, stream: IO[str], args: argparse.Namespace) -> None:
    head = {"algorithm": args.algorithm, "seed": args.seed, "offset": args.offset, "count": args.count}
    if args.dimensions is not None:
        head["dimensions"] = args.dimensions
    head["dtype"] = args.dtype
    text_head = json.dumps(head)
    stream.write(text_head[:-1] + ', "samples": [')
    # Plain rows are [x, y]; padded rows [[x0, y0], [x1, y1], ...], as the array's shape.
    rows = _text_rows(samples, "[{},{}],") if samples.ndim == 2 else _text_rows(samples, "[{}],", "[{},{}]")
    for i, text in enumerate(rows):
        stream.write(("," if i else "") + text[:-1])
    stream.write("]}\n")


def _write(samples: Any, fmt: str, args: argparse.Namespace, binary: IO[bytes], text: IO[str]) -> None:
    import numpy as np

    if fmt == "npy":
        np.save(binary, samples, allow_pickle=False)
    elif fmt == "bin":
        binary.write(samples.astype(samples.dtype.newbyteorder("<"), copy=False).tobytes())
    elif fmt == "csv":
        _write_csv(samples, text)
    else:
        _write_json(samples, text, args)


def _cmd_generate(args: argparse.Namespace) -> int:
    samples = ppj.generate(
        args.count,
        args.seed,
        offset=args.offset,
        dtype=args.dtype,
        backend=args.backend,
        algorithm=args.algorithm,
        dimensions=args.dimensions,
    )
    if args.output is None or args.output == "-":
        fmt = args.format or "csv"
        if fmt in ("npy", "bin") and sys.stdout.isatty():
            raise CliError(f"refusing to write {fmt} (binary) to a terminal: use -o FILE or a pipe", EXIT_USAGE)
        sys.stdout.flush()
        _write(samples, fmt, args, sys.stdout.buffer, sys.stdout)
        sys.stdout.flush()
        return 0
    fmt = _format_of(args.output, args.format)
    if fmt in ("npy", "bin"):
        with open(args.output, "wb") as binary:
            _write(samples, fmt, args, binary, sys.stdout)
    else:
        with open(args.output, "w", encoding="utf-8", newline="\n") as text:
            _write(samples, fmt, args, sys.stdout.buffer, text)
    return 0


def _cmd_frame(args: argparse.Namespace) -> int:
    return _frame_cli.run(args, _format_of, lambda message: CliError(message, EXIT_USAGE))


def _cmd_info(args: argparse.Namespace) -> int:
    backends = ppj.backends()
    if args.json:
        document = {
            "version": ppj.__version__,
            "algorithm": ppj.ALGORITHM,
            "algorithms": list(ppj.ALGORITHMS),
            "backends": backends,
        }
        print(json.dumps(document, indent=2))
        return 0
    print(f"ppj {ppj.__version__}, algorithm {ppj.ALGORITHM}")
    print(f"algorithms: {', '.join(ppj.ALGORITHMS)} (--algorithm; the default is {ppj.ALGORITHM})")
    width = max(len(b["name"]) for b in backends)
    for b in backends:
        state = b["device"] if b["available"] else b["reason"]
        print(f"  {b['name']:<{width}}  {state}")
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    if os.path.splitext(args.output)[1].lower() != ".png":
        raise CliError(f"the plot is a PNG: -o must end in .png; got {args.output!r}", EXIT_USAGE)
    samples = ppj.generate(
        args.count, args.seed, offset=args.offset, dtype="float64", backend=args.backend, algorithm=args.algorithm
    )
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise CliError("ppj plot needs matplotlib: pip install 'ppj[plot]'") from None
    from ppj import _plot

    title = f"{args.algorithm}, seed {args.seed}, count {args.count}, offset {args.offset}"
    if args.grid:
        title += f", grid {1 << args.grid}x{1 << args.grid}"
    _plot.draw(
        samples, args.output, title=title, offset=args.offset, grid=args.grid, levels=args.levels, size=args.size
    )
    return 0


def _handed_commands() -> dict[str, importlib.metadata.EntryPoint]:
    """Command name -> its entry point in the group ``ppj.commands`` of the installed distributions."""
    found: dict[str, importlib.metadata.EntryPoint] = {}
    for entry in importlib.metadata.entry_points(group=COMMAND_GROUP):
        if entry.name not in OWN_COMMANDS:
            found.setdefault(entry.name, entry)
    return found


def _run_handed(command: str, entry: importlib.metadata.EntryPoint | None, argv: Sequence[str]) -> int:
    """``ppj COMMAND ARGS``: the entry point's function called with ARGS; a clear error when it cannot be loaded."""
    if entry is None:
        raise CliError(
            f"'ppj {command}' is not available: no installed package declares it "
            f"(entry-point group {COMMAND_GROUP}): pip install 'ppj[{command}]'"
        )
    package = entry.module.partition(".")[0]
    try:
        main: Callable[[list[str]], int | None] = entry.load()
    except ImportError as error:
        raise _unavailable(command, package, error) from None
    except AttributeError:
        raise CliError(f"'ppj {command}' is not available: the package {package} has no {entry.attr}()") from None
    return int(main(list(argv)) or 0)


def _unavailable(command: str, package: str, error: ImportError) -> CliError:
    """Why ``ppj COMMAND`` cannot run: its package is missing, or a module it needs is missing."""
    extra = f"pip install 'ppj[{command}]'" if command in HANDED_COMMANDS else f"install what {package} needs"
    if error.name == package:
        return CliError(f"'ppj {command}' is not available: the package {package} is not installed")
    if error.name is None:
        return CliError(f"'ppj {command}' cannot be loaded ({error}): {extra}")
    top = error.name.partition(".")[0]  # what pip installs: starlette for starlette.applications
    return CliError(f"'ppj {command}' needs the module {top}: {extra}")


def _add_generate(commands: Any) -> None:
    """`ppj generate`: its arguments and their integer ranges."""
    generate = commands.add_parser("generate", help="write samples to a file or standard output")
    generate.add_argument("count", metavar="COUNT", help="number of samples, 0..2^32")
    generate.add_argument("--seed", "-s", default="0", help="the sequence, 0..2^64-1 (default 0)")
    generate.add_argument("--offset", "-k", default="0", help="first sample index (default 0)")
    generate.add_argument("--dtype", "-d", choices=DTYPES, default="float32", help="element type (default float32)")
    generate.add_argument("--backend", "-b", choices=BACKENDS, default="auto", help="backend (default auto)")
    generate.add_argument(
        "--algorithm", "-a", choices=ALGORITHMS, default=ppj.ALGORITHM, help=f"the sequence (default {ppj.ALGORITHM})"
    )
    generate.add_argument(
        "--dimensions",
        "-D",
        metavar="D",
        help=f"D decorrelated pairs per sample, 1..{MAX_DIMENSIONS}: rows of D (x, y) pairs (default: one pair; "
        "sobol-1: pairs 2k and 2k+1 one 4D point)",
    )
    generate.add_argument(
        "--output", "-o", metavar="FILE", help="FILE.npy, .bin, .csv or .json (default: CSV on standard output)"
    )
    generate.add_argument("--format", "-f", choices=FORMATS, help="the format, whatever the suffix")
    generate.set_defaults(
        run=_cmd_generate,
        integers=[
            ("count", "count", 0, INDEX_SPACE),
            ("seed", "--seed", 0, MAX_SEED),
            ("offset", "--offset", 0, INDEX_SPACE),
            ("dimensions", "--dimensions", 1, MAX_DIMENSIONS),
        ],
    )


def _add_plot(commands: Any) -> None:
    """`ppj plot`: its arguments and their integer ranges."""
    plot = commands.add_parser(
        "plot",
        help="draw the samples as a PNG",
        description="Draws samples offset..offset+COUNT-1 in the unit square, titled with the algorithm, seed, count "
        "and offset. --levels colours each prefix level (sample 0, 1-3, 4-15, ...): the first 4^k samples fill "
        "the 2^k x 2^k grid one per cell, and each level fills the gaps the ones before it left.",
    )
    plot.add_argument("count", metavar="COUNT", help=f"number of samples, 1..{PLOT_MAX_COUNT}")
    plot.add_argument("--seed", "-s", default="0", help="the sequence (default 0)")
    plot.add_argument("--offset", "-k", default="0", help="first sample index (default 0)")
    plot.add_argument("--backend", "-b", choices=BACKENDS, default="auto", help="backend (default auto)")
    plot.add_argument(
        "--algorithm", "-a", choices=ALGORITHMS, default=ppj.ALGORITHM, help=f"the sequence (default {ppj.ALGORITHM})"
    )
    plot.add_argument(
        "--grid", "-g", metavar="K", help=f"draw the 2^K x 2^K grid of 4^K cells, K in 0..{PLOT_MAX_GRID}"
    )
    plot.add_argument(
        "--levels",
        "-l",
        action="store_true",
        help="one colour per prefix level: sample 0, samples 1-3, 4-15, ..., 4^(k-1)..4^k-1",
    )
    plot.add_argument("--size", default="800", help=f"width and height in pixels, 64..{PLOT_MAX_SIZE} (default 800)")
    plot.add_argument("--output", "-o", metavar="FILE.png", required=True, help="the PNG to write")
    plot.set_defaults(
        run=_cmd_plot,
        integers=[
            ("count", "count", 1, PLOT_MAX_COUNT),
            ("seed", "--seed", 0, MAX_SEED),
            ("offset", "--offset", 0, INDEX_SPACE),
            ("grid", "--grid", 0, PLOT_MAX_GRID),
            ("size", "--size", 64, PLOT_MAX_SIZE),
        ],
    )


def _parser(handed: Sequence[str]) -> argparse.ArgumentParser:
    parser = _Parser(prog="ppj", description="Progressive 2D sample sequences (pj-1, pmj02-1, sobol-1).")
    parser.add_argument("--version", action="version", version=f"ppj {ppj.__version__} ({ppj.ALGORITHM})")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    _add_generate(commands)
    _frame_cli.add_parser(commands, _cmd_frame, FORMATS)
    info = commands.add_parser("info", help="version, algorithms, backends and their devices")
    info.add_argument("--json", action="store_true", help="machine-readable output")
    info.set_defaults(run=_cmd_info, integers=[])

    _add_plot(commands)

    for name in sorted(set(HANDED_COMMANDS) | set(handed)):
        what = HANDED_COMMANDS.get(name, "a command of an installed package")
        commands.add_parser(name, help=f"{what} (arguments go to the package that declares it)", add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the ``ppj`` command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    try:
        handed = _handed_commands()
        if args_list and (args_list[0] in handed or args_list[0] in HANDED_COMMANDS):
            return _run_handed(args_list[0], handed.get(args_list[0]), args_list[1:])
        parser = _parser(list(handed))
        args = parser.parse_args(args_list)
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        _integers(args)
        return int(args.run(args))
    except CliError as error:
        return _fail(error.args[0], error.status, args_list)
    except ppj.BackendUnavailableError as error:
        return _fail(str(error), EXIT_FAILURE, args_list)
    except (TypeError, ValueError) as error:
        return _fail(str(error), EXIT_USAGE, args_list)
    except MemoryError as error:
        detail = f" ({error})" if str(error) else ""
        return _fail(f"out of memory{detail}: ask for fewer samples", EXIT_FAILURE, args_list)
    except OSError as error:
        if isinstance(error, BrokenPipeError):
            # The reader went away (e.g. `ppj generate ... | head`): not an error worth a message.
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 0
        where = f"{error.filename}: " if error.filename else ""
        return _fail(f"{where}{error.strerror or error}", EXIT_FAILURE, args_list)
    except KeyboardInterrupt:
        return 130
    except Exception as error:  # a bug, still one line: the command line never shows a traceback
        return _fail(f"unexpected {type(error).__name__}: {error}", EXIT_FAILURE, args_list)


def _fail(message: str, status: int, argv: Sequence[str]) -> int:
    """Prints the one-line error on standard error; returns the exit status."""
    command = argv[0] if argv and argv[0] in (*OWN_COMMANDS, *HANDED_COMMANDS, *_handed_commands()) else None
    prog = f"ppj {command}" if command else "ppj"
    print(f"{prog}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
