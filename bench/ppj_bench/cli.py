"""``ppj bench`` arguments and the two runs: speed (default) and ``--accuracy``."""

from __future__ import annotations

import argparse
import importlib.util
import shlex
import sys
from collections.abc import Callable, Sequence

from ppj_bench import core


def _int_in(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer in low..high, with the range in the message."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer in {low}..{high}; got '{text}'") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be an integer in {low}..{high}; got {value}")
        return value

    return parse


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ppj bench",
        description="Benchmarks of ppj: the core against the published PJ loop and memset (the seed paper's "
        "Table 1 on this machine), the Python peers, and (--accuracy) the speed/accuracy trade.",
    )
    p.add_argument("--quick", action="store_true", help="counts 4^2..4^11 and 7 runs (under two minutes)")
    p.add_argument("--accuracy", action="store_true", help="the accuracy study instead of the speed run")
    p.add_argument(
        "--sobol1-check",
        action="store_true",
        help="only the sobol-1 check: ppj.generate(4096, s, algorithm='sobol-1', dimensions=2) over seeds 0..4095 "
        "on the three 4D integrands (relative RMSE, spread, kurtosis; exit status 3 when a target is missed)",
    )
    p.add_argument("--json", metavar="FILE", help="also write the results (JSON) to FILE")
    p.add_argument("--core-bench", metavar="PATH", help="the ppj_core_bench program (default: found automatically)")
    p.add_argument("--out-dir", metavar="DIR", help="where results go (default: bench/results of the source tree)")
    p.add_argument("--machine", metavar="LABEL", help="file-name label of this machine (default: CPU model + CPUs)")
    p.add_argument("--runs", type=_int_in(1, 1000), help="timed runs per point, 1..1000 (default 7 quick, 9 full)")
    p.add_argument("--max-level", type=_int_in(2, 13), help="largest count 4^K, 2..13 (default 11 quick, 12 full)")
    p.add_argument(
        "--dtype",
        choices=["float32", "float64", "uint32"],
        default="float32",
        help="output dtype of the core benchmark (default float32)",
    )
    p.add_argument(
        "--seeds", type=_int_in(8, 4096), default=256, help="seeds for the integration error, 8..4096 (default 256)"
    )
    p.add_argument("--no-core", action="store_true", help="skip the C++ core benchmark")
    p.add_argument("--no-peers", action="store_true", help="skip the Python peers and ppj.generate")
    p.add_argument("--no-plots", action="store_true", help="write no PNG files")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--http",
        action="store_true",
        help="run the HTTP load benchmark (bench/http/run.py) instead; the other arguments go to it",
    )
    p.add_argument(
        "--fuzz-http",
        action="store_true",
        help="fuzz the service's HTTP layer (bench/http/fuzz.py) instead; the other arguments go to it",
    )
    return p


def missing_modules(args: argparse.Namespace) -> list[str]:
    """What the run would import and cannot, each with what needs it: checked before anything is measured."""
    needs = [
        (
            "scipy",
            "scrambled Sobol" + ("" if args.accuracy or args.sobol1_check else " (or --no-peers)"),
            args.accuracy or args.sobol1_check or not args.no_peers,
        )
    ]
    needs += [("matplotlib", "the plots (or --no-plots)", not args.no_plots)]
    needs += [("tqdm", "the progress bar (or --no-progress)", not args.no_progress)]
    return [f"{name} for {what}" for name, what, needed in needs if needed and importlib.util.find_spec(name) is None]


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--http" in argv or "--fuzz-http" in argv:  # the rest of the arguments belong to the HTTP benchmark
        from ppj_bench import http

        return http.run(argv)
    args = parser().parse_args(argv)
    missing = missing_modules(args)
    if missing:
        print(f"ppj bench: needs {', '.join(missing)}: pip install 'ppj[bench]'", file=sys.stderr)
        return 1
    command = "ppj bench " + " ".join(shlex.quote(a) for a in argv)
    try:
        if args.sobol1_check:
            from ppj_bench import accuracy_4d

            return accuracy_4d.run_check(args, command.strip())
        if args.accuracy:
            from ppj_bench import accuracy

            return accuracy.run(args, command.strip())
        from ppj_bench import run_speed

        return run_speed.run(args, command.strip())
    except (core.CoreBenchError, AssertionError) as error:
        print(f"ppj bench: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("ppj bench: interrupted", file=sys.stderr)
        return 130


__all__ = ["main"]
