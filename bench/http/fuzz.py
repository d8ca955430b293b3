"""The long fuzz run of the service's HTTP layer (a program, not a test; `ppj bench --fuzz-http`).

Feeds the layer arbitrary bytes in arbitrary pieces over the fake transport and clock (ppj_service.fuzzing: no
exception escapes, nothing hangs, every response parses under h11, nothing is written after a close) for a bounded
time, with atheris (coverage-guided, libFuzzer's engine over the instrumented layer) where it is installed, else
with the seeded mutator of ppj_service.fuzzing. Then it replays the corpus the run ended with under coverage.py and
reports the branch coverage of the layer's four modules. Prints a table and writes JSON
(bench/results/http-fuzz-<machine>.json); exits 1 on a finding, whose input is in the JSON and in the output.

    python bench/http/fuzz.py [--seconds S] [--engine auto|atheris|random] [--seed N] [--json FILE]
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import importlib.util
import inspect
import io
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

LAYER = ("protocol.py", "exchange.py", "heads.py", "rules.py")
HERE = Path(__file__).resolve()


def _child(corpus: str, artifacts: str, seconds: float) -> None:
    """The atheris run itself (in its own process: libFuzzer ends the process when it is done)."""
    import atheris

    from ppj_service import exchange, fuzzing, heads, protocol, rules

    # The layer's own functions instrumented in place (the editable install imports through a custom loader, which
    # atheris.instrument_imports does not see through).
    for module in (protocol, exchange, heads, rules):
        for obj in vars(module).values():
            if getattr(obj, "__module__", None) != module.__name__:
                continue
            functions = [obj] if inspect.isfunction(obj) else list(vars(obj).values()) if inspect.isclass(obj) else []
            for function in functions:
                if inspect.isfunction(function):
                    atheris.instrument_func(function)
    fuzzing.quiet()
    loop = fuzzing.FakeClockLoop()

    def one_input(data: bytes) -> None:
        fuzzing.check(loop, data)

    args = [sys.argv[0], corpus, f"-max_total_time={max(1, int(seconds))}", f"-artifact_prefix={artifacts}/"]
    args += ["-print_final_stats=1", "-max_len=4096", "-timeout=10", "-rss_limit_mb=4096"]
    atheris.Setup(args, one_input)
    atheris.Fuzz()


def run_atheris(seconds: float, workdir: Path) -> dict[str, Any]:
    from ppj_service import fuzzing

    corpus = workdir / "corpus"
    artifacts = workdir / "artifacts"
    corpus.mkdir()
    artifacts.mkdir()
    for i, data in enumerate(fuzzing.corpus()):
        (corpus / f"seed-{i:03d}").write_bytes(data)
    cmd = [sys.executable, str(HERE), "--child", str(corpus), str(artifacts), str(seconds)]
    done = subprocess.run(cmd, capture_output=True, text=True, errors="replace", timeout=seconds + 300)
    log = done.stderr
    stats = {k: int(v) for k, v in re.findall(r"stat::(\w+):\s+(\d+)", log)}
    last = re.findall(r"#(\d+)\s+\w+\s+cov: (\d+) ft: (\d+) corp: (\d+)", log)
    findings = []
    for path in sorted(artifacts.iterdir()):
        findings.append({"file": path.name, "input": path.read_bytes().hex()})
    if done.returncode != 0 and not findings:
        findings.append({"file": "", "input": "", "log": log[-4000:]})
    return {
        "engine": "atheris",
        "inputs": stats.get("number_of_executed_units", int(last[-1][0]) if last else 0),
        "exec_per_s": stats.get("average_exec_per_sec", 0),
        "libfuzzer_edges": int(last[-1][1]) if last else 0,
        "libfuzzer_features": int(last[-1][2]) if last else 0,
        "corpus": len(list(corpus.iterdir())),
        "findings": findings,
        "traceback": _traceback(log) if findings else "",
        "corpus_dir": corpus,
    }


def _traceback(log: str) -> str:
    start = log.find("=== Uncaught Python exception")
    return log[start : start + 4000] if start >= 0 else log[-4000:]


def run_random(seconds: float, seed: int, workdir: Path) -> dict[str, Any]:
    import random

    from ppj_service import fuzzing

    rng = random.Random(seed)
    fuzzing.quiet()
    loop = fuzzing.FakeClockLoop()
    pool = fuzzing.corpus()
    corpus = workdir / "corpus"
    corpus.mkdir()
    findings: list[dict[str, str]] = []
    inputs = 0
    end = time.monotonic() + seconds
    try:
        while time.monotonic() < end:
            data = pool[inputs] if inputs < len(pool) else fuzzing.mutate(rng, rng.choice(pool))
            inputs += 1
            try:
                fuzzing.check(loop, data)
            except fuzzing.Finding as exc:
                findings.append({"file": "", "input": data.hex(), "finding": str(exc)[:2000]})
                break
            if inputs > len(pool) and rng.random() < 0.05:
                pool.append(data)
    finally:
        loop.shut()
    for i, data in enumerate(pool):
        (corpus / f"input-{i:05d}").write_bytes(data)
    return {"engine": "random", "seed": seed, "inputs": inputs, "exec_per_s": round(inputs / seconds),
            "corpus": len(pool), "findings": findings, "traceback": "", "corpus_dir": corpus}  # fmt: skip


def replay_coverage(corpus: Path) -> dict[str, float]:
    """Branch coverage of the layer's modules over the whole final corpus, replayed in a fresh process (so that the
    modules are measured from their import on)."""
    cmd = [sys.executable, str(HERE), "--replay", str(corpus)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=3600)
    figures: dict[str, float] = json.loads(done.stdout.splitlines()[-1])
    return figures


def _replay(corpus: Path) -> dict[str, float]:
    import coverage

    cov = coverage.Coverage(branch=True, include=[f"*/ppj_service/{name}" for name in LAYER], data_file=None)
    cov.start()
    from ppj_service import fuzzing

    fuzzing.quiet()
    loop = fuzzing.FakeClockLoop()
    try:
        for path in sorted(corpus.iterdir()):
            with contextlib.suppress(fuzzing.Finding):  # already reported by the run
                fuzzing.check(loop, path.read_bytes())
    finally:
        loop.shut()
        cov.stop()
    out = {}
    for name in LAYER:
        files = [f for f in cov.get_data().measured_files() if f.endswith(os.sep + name)]
        if files:  # statements and branches together, as `coverage report --branch` gives them
            out[name] = round(cov.report(include=files, file=io.StringIO()), 1)
    return out


def describe_machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} CPUs"


def _label(machine: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", machine.lower()).strip("-")[:60]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        _child(argv[1], argv[2], float(argv[3]))
        return 0
    if argv[:1] == ["--replay"]:
        print(json.dumps(_replay(Path(argv[1]))))
        return 0
    p = argparse.ArgumentParser(prog="bench/http/fuzz.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=300.0, help="how long to fuzz (default 300)")
    p.add_argument("--engine", choices=("auto", "atheris", "random"), default="auto", help="the fuzz engine")
    p.add_argument("--seed", type=int, default=0, help="the random engine's seed (default 0)")
    p.add_argument("--json", metavar="FILE", help="where to write the results (default bench/results/...)")
    args = p.parse_args(argv)
    if not 1 <= args.seconds <= 86400:
        p.error(f"--seconds must be in 1..86400, not {args.seconds:g}")
    engine = args.engine
    if engine == "auto":
        engine = "atheris" if importlib.util.find_spec("atheris") else "random"
    if engine == "atheris" and importlib.util.find_spec("atheris") is None:
        p.error("--engine atheris: atheris is not installed (pip install atheris; wheels for CPython <= 3.11)")
    machine = describe_machine()
    with tempfile.TemporaryDirectory() as tmp:
        started = time.monotonic()
        result = run_atheris(args.seconds, Path(tmp)) if engine == "atheris" else run_random(
            args.seconds, args.seed, Path(tmp)
        )  # fmt: skip
        result["seconds"] = round(time.monotonic() - started, 1)
        result["branch_coverage_percent"] = replay_coverage(result.pop("corpus_dir"))
    result.update(machine=machine, date=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"))
    result["command"] = "bench/http/fuzz.py " + " ".join(argv)
    _print(result)
    out = Path(args.json) if args.json else HERE.parents[1] / "results" / f"http-fuzz-{_label(machine)}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 1 if result["findings"] else 0


def _print(result: dict[str, Any]) -> None:
    print(f"HTTP layer fuzz run ({result['engine']}) on {result['machine']}, {result['seconds']} s")
    print("| inputs | inputs/s | corpus | findings |")
    print("| ---: | ---: | ---: | ---: |")
    print(f"| {result['inputs']:,} | {result['exec_per_s']:,} | {result['corpus']:,} | {len(result['findings'])} |")
    if "libfuzzer_edges" in result:
        print(f"libFuzzer: {result['libfuzzer_edges']} edges, {result['libfuzzer_features']} features")
    cover = ", ".join(f"{name} {pc}%" for name, pc in result["branch_coverage_percent"].items())
    print(f"branch coverage of the final corpus, replayed: {cover}")
    for finding in result["findings"]:
        print("FINDING:", finding.get("finding", "") or finding.get("file", ""), finding.get("input", "")[:400])
    if result["traceback"]:
        print(result["traceback"])


if __name__ == "__main__":
    sys.exit(main())
