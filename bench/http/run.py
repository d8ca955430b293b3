"""HTTP load benchmark of `ppj serve` on loopback (a program, not a test).

Starts `ppj serve` and the bare calibration app (bench/http/bare.py: Starlette alone, on the same server stack) on
free 127.0.0.1 ports, then measures in interleaved rounds, each scenario for a bounded time:
  - requests/s and p50/p99 latency of /healthz, of a cached count=1024 request in json and in bin,
  - a cached 2^22-sample bin response (32 MiB) in MB/s,
  - the bare app's /healthz and its 32 MiB bytes body,
then cache misses (new seeds, one at a time) against the core's own time for the same count, in-process. It prints
the medians over the rounds, the two ratios that say what the service costs over the framework (cached json
count=1024 / bare /healthz, and bulk bin / bare 32 MiB body), and writes JSON (bench/results/http-<machine>.json).

Load comes from wrk when it is installed (scripts/install-deps.sh bench), else from a small asyncio client in this
file (itself slower than the server on a small machine, so its figures are a lower bound).

    python bench/http/run.py [--duration S] [--rounds N] [--connections N] [--quick] [--json FILE]
                             [--client auto|wrk|python] [--compare-uvicorn]
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import datetime
import http.client
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ppj_service.testing import ServerError, free_port, running

ROOT = Path(__file__).resolve().parents[2]
BIG = 1 << 22


# ---- the server -----------------------------------------------------------------------------------------------


@contextlib.contextmanager
def server(backend: str, cache_bytes: str) -> Iterator[str]:
    port = free_port()
    with process(_serve_command(port, backend, cache_bytes), port) as base:
        yield base


@contextlib.contextmanager
def bare(server_kind: str = "ppj") -> Iterator[str]:
    port = free_port()
    with process(
        [sys.executable, str(Path(__file__).with_name("bare.py")), str(port), "--server", server_kind], port
    ) as b:
        yield b


def _serve_command(port: int, backend: str, cache_bytes: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "ppj_service",
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--no-access-log",
        "--log-level",
        "warning",
        "--backend",
        backend,
        "--cache-bytes",
        cache_bytes,
        "--max-count",
        str(BIG),
    ]


@contextlib.contextmanager
def process(cmd: list[str], port: int) -> Iterator[str]:
    """The server of `cmd` started and healthy (ppj_service.testing), its base URL; stopped after."""
    try:
        with running(cmd, port) as proc:
            yield proc.base
    except ServerError as exc:
        raise SystemExit(str(exc)) from None


def fetch(base: str, path: str) -> bytes:
    with urllib.request.urlopen(base + path, timeout=120) as r:
        return r.read()


# ---- load: wrk ------------------------------------------------------------------------------------------------

_UNITS = {"us": 1e-3, "ms": 1.0, "s": 1e3, "m": 60e3}


def _ms(text: str) -> float:
    m = re.fullmatch(r"([0-9.]+)(us|ms|s|m)", text)
    if m is None:
        raise ValueError(f"unexpected wrk latency {text!r}")
    return float(m.group(1)) * _UNITS[m.group(2)]


def load_wrk(url: str, duration: float, connections: int, threads: int) -> dict[str, Any]:
    # A long timeout: a 32 MiB body on a busy 2-core machine can take longer than wrk's default 2 s.
    cmd = [
        "wrk",
        f"-t{threads}",
        f"-c{connections}",
        f"-d{max(1, round(duration))}s",
        "--timeout",
        "30s",
        "--latency",
        url,
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=duration + 60, check=True).stdout
    pct = dict(re.findall(r"^\s+(50|75|90|99)%\s+(\S+)$", out, re.MULTILINE))
    total = re.search(r"^\s+(\d+) requests in ([0-9.]+)(\w+),", out, re.MULTILINE)
    bad = re.search(r"Non-2xx or 3xx responses: (\d+)", out)
    errors = re.search(r"Socket errors: (.*)$", out, re.MULTILINE)
    rate = re.search(r"Requests/sec:\s+([0-9.]+)", out)
    if rate is None:
        raise RuntimeError(f"{' '.join(cmd)} printed no 'Requests/sec:' line: {out.strip()[-500:]!r}")
    return {
        "requests_per_s": float(rate.group(1)),
        "p50_ms": _ms(pct["50"]) if "50" in pct else float("nan"),
        "p99_ms": _ms(pct["99"]) if "99" in pct else float("nan"),
        "requests": int(total.group(1)) if total else None,
        "non_2xx": int(bad.group(1)) if bad else 0,
        "socket_errors": errors.group(1).strip() if errors else None,
        "client": f"wrk -t{threads} -c{connections}",
    }


# ---- load: asyncio client -------------------------------------------------------------------------------------


async def _connection(
    host: str, port: int, request: bytes, deadline: float, latencies: list[float], statuses: dict[int, int]
) -> None:
    reader, writer = await asyncio.open_connection(host, port)
    try:
        while time.perf_counter() < deadline:
            t0 = time.perf_counter()
            writer.write(request)
            head = await reader.readuntil(b"\r\n\r\n")
            status = int(head.split(b" ", 2)[1])
            length = 0
            for line in head.split(b"\r\n")[1:]:
                name, _, value = line.partition(b":")
                if name.strip().lower() == b"content-length":
                    length = int(value)
            await reader.readexactly(length)
            latencies.append((time.perf_counter() - t0) * 1e3)
            statuses[status] = statuses.get(status, 0) + 1
    finally:
        writer.close()


def load_python(url: str, duration: float, connections: int) -> dict[str, Any]:
    m = re.fullmatch(r"http://([^:/]+):(\d+)(/.*)", url)
    assert m is not None
    host, port, path = m.group(1), int(m.group(2)), m.group(3)
    request = f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\n\r\n".encode()
    latencies: list[float] = []
    statuses: dict[int, int] = {}

    async def main() -> float:
        t0 = time.perf_counter()
        deadline = t0 + duration
        await asyncio.gather(
            *(_connection(host, port, request, deadline, latencies, statuses) for _ in range(connections))
        )
        return time.perf_counter() - t0

    elapsed = asyncio.run(main())
    latencies.sort()
    return {
        "requests_per_s": len(latencies) / elapsed,
        "p50_ms": latencies[len(latencies) // 2],
        "p99_ms": latencies[min(len(latencies) - 1, int(len(latencies) * 0.99))],
        "requests": len(latencies),
        "non_2xx": sum(n for s, n in statuses.items() if not 200 <= s < 400),
        "socket_errors": None,
        "client": f"python asyncio, {connections} connections",
    }


# ---- misses ---------------------------------------------------------------------------------------------------


def misses(base: str, count: int, runs: int, backend: str, seed0: int) -> dict[str, Any]:
    """Requests for new seeds (each a miss), interleaved with the core making the same count in this process, then
    the same requests again (hits).

    The core is timed twice: into fresh memory (a new anonymous mapping each time, so its pages fault in while it
    writes, as they do for a new cache entry in the server) and into memory already written once (its floor).
    """
    import mmap

    import numpy as np

    import ppj

    host, port = base.removeprefix("http://").split(":")
    conn = http.client.HTTPConnection(host, int(port), timeout=120)

    def get(seed: int) -> float:
        t0 = time.perf_counter()
        conn.request("GET", f"/v1/samples?count={count}&seed={seed}&format=bin")
        r = conn.getresponse()
        body = r.read()
        elapsed = (time.perf_counter() - t0) * 1e3
        assert r.status == 200 and len(body) == count * 8, (r.status, len(body))
        return elapsed

    def core(seed: int, out: np.ndarray) -> float:
        t0 = time.perf_counter()
        ppj.generate(count, seed, backend=backend, out=out)
        return (time.perf_counter() - t0) * 1e3

    warm_out = np.zeros((count, 2), dtype=np.float32)
    core(0, warm_out)  # warm-up
    seeds = [seed0 + i for i in range(runs)]
    miss, fresh, warm = [], [], []
    for s in seeds:
        miss.append(get(s))
        with mmap.mmap(-1, count * 8) as buf:
            out = np.frombuffer(buf, dtype=np.float32).reshape(count, 2)
            fresh.append(core(s + (1 << 40), out))
            del out
        warm.append(core(s + (1 << 41), warm_out))
    hit = [get(s) for s in seeds]
    conn.close()
    return {
        "count": count,
        "runs": runs,
        "miss_ms": statistics.median(miss),
        "hit_ms": statistics.median(hit),
        "core_fresh_ms": statistics.median(fresh),
        "core_warm_ms": statistics.median(warm),
        "miss_minus_hit_ms": statistics.median(miss) - statistics.median(hit),
    }


# ---- the machine ----------------------------------------------------------------------------------------------


def describe_machine() -> tuple[dict[str, Any], str]:
    try:
        import ppj
        from ppj_bench import machine

        info = machine.describe(ppj)
        return info, machine.label(info)
    except ImportError:
        info = {
            "cpu": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(),
            "python": platform.python_version(),
            "os": platform.platform(),
        }
        label = re.sub(r"[^a-z0-9]+", "-", f"{info['cpu']}-{info['cpu_count']}cpu".lower()).strip("-")
        return info, label


# ---- main -----------------------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bench/http/run.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=5.0, help="seconds per load scenario and round (default 5)")
    p.add_argument("--rounds", type=int, default=3, help="interleaved rounds; medians are reported (default 3)")
    p.add_argument("--connections", type=int, default=32, help="concurrent connections (default 32)")
    p.add_argument("--threads", type=int, default=1, help="wrk threads (default 1)")
    p.add_argument("--client", choices=("auto", "wrk", "python"), default="auto", help="load generator")
    p.add_argument("--backend", default="auto", help="the server's and the core's backend (default auto)")
    p.add_argument("--miss-runs", type=int, default=7, help="new seeds per miss measurement (default 7)")
    p.add_argument("--quick", action="store_true", help="1 s per scenario, 1 round, 3 misses: a smoke run")
    p.add_argument(
        "--compare-uvicorn", action="store_true", help="also run the bare app on uvicorn (if installed) for comparison"
    )
    p.add_argument("--machine", metavar="LABEL", help="file-name label of this machine (default: CPU model + CPUs)")
    p.add_argument("--json", metavar="FILE", help="where to write the results (default bench/results/http-LABEL.json)")
    return p


#: (name, which server, path, whether the body is large): measured in this order in every round.
SCENARIOS = [
    ("bare /healthz", "bare", "/healthz", False),
    ("json count=1024 (cached)", "ppj", "/v1/samples?count=1024&seed=1", False),
    ("bare 32 MiB body", "bare", "/body", True),
    (f"bin count={BIG} (cached)", "ppj", f"/v1/samples?count={BIG}&seed=1&format=bin", True),
    ("healthz", "ppj", "/healthz", False),
    ("bin count=1024 (cached)", "ppj", "/v1/samples?count=1024&seed=1&format=bin", False),
]
UVICORN_SCENARIOS = [
    ("uvicorn bare /healthz", "uvicorn", "/healthz", False),
    ("uvicorn bare 32 MiB body", "uvicorn", "/body", True),
]
LARGE_CONNECTIONS = 4


def _median_row(runs: list[dict[str, Any]]) -> dict[str, Any]:
    row = dict(runs[0])
    for key in ("requests_per_s", "p50_ms", "p99_ms", "MB_per_s"):
        if key in row:
            row[key] = statistics.median(r[key] for r in runs)
    row["non_2xx"] = sum(r["non_2xx"] for r in runs)
    row["rounds"] = [{k: r[k] for k in ("requests_per_s", "p50_ms", "p99_ms") if k in r} for r in runs]
    return row


def _settings_error(args: argparse.Namespace) -> str | None:
    """Why the arguments cannot run (with the allowed ranges), or None; --quick shortens the run first."""
    if args.quick:
        args.duration, args.miss_runs, args.rounds = 1.0, 3, 1
    if not (
        0.5 <= args.duration <= 120
        and 1 <= args.connections <= 1024
        and 1 <= args.miss_runs <= 100
        and 1 <= args.rounds <= 20
    ):
        return (
            "bench/http: --duration must be in 0.5..120 s, --rounds in 1..20, --connections in 1..1024,"
            " --miss-runs in 1..100"
        )
    if args.client == "wrk" and not shutil.which("wrk"):
        return "bench/http: --client wrk, but wrk is not installed"
    return None


def _scenarios(args: argparse.Namespace) -> tuple[list[tuple[str, str, str, bool]], bool]:
    """The scenarios to load, and whether uvicorn's are among them (--compare-uvicorn with uvicorn installed)."""
    scenarios = list(SCENARIOS)
    if args.compare_uvicorn:
        try:
            import uvicorn  # noqa: F401
        except ImportError:
            print("bench/http: --compare-uvicorn, but uvicorn is not installed; skipped", file=sys.stderr)
            return scenarios, False
        return scenarios + UVICORN_SCENARIOS, True
    return scenarios, False


def _measure(
    args: argparse.Namespace,
    load: Callable[[str, int], dict[str, Any]],
    scenarios: list[tuple[str, str, str, bool]],
    uvicorn_ok: bool,
) -> tuple[dict[str, list[dict[str, Any]]], list[dict[str, Any]], dict[str, Any]]:
    """Every scenario in every round (interleaved), the misses, and the server's /v1/info."""
    runs: dict[str, list[dict[str, Any]]] = {name: [] for name, *_ in scenarios}
    with contextlib.ExitStack() as stack:
        bases = {"ppj": stack.enter_context(server(args.backend, "1GiB")), "bare": stack.enter_context(bare())}
        if uvicorn_ok:
            bases["uvicorn"] = stack.enter_context(bare("uvicorn"))
        for _, which, path, _ in scenarios:
            fetch(bases[which], path)  # fill the cache: these are hits from now on
        for round_no in range(args.rounds):
            for name, which, path, large in scenarios:
                print(f"  round {round_no + 1}/{args.rounds}: {name} ...", file=sys.stderr, flush=True)
                connections = min(LARGE_CONNECTIONS, args.connections) if large else args.connections
                r = load(bases[which] + path, connections)
                r.update(name=name, server=which, path=path, connections=connections)
                if large:
                    body_bytes = BIG * 8 if which == "ppj" else 32 << 20
                    r["body_bytes"] = body_bytes
                    r["MB_per_s"] = r["requests_per_s"] * body_bytes / 1e6
                runs[name].append(r)
        base = bases["ppj"]
        seed0 = int(time.time()) * 1000
        print("  misses ...", file=sys.stderr, flush=True)
        miss_rows = [
            misses(base, count, args.miss_runs, args.backend, seed0 + i * 1000)
            for i, count in enumerate((1024, 1 << 20))
        ]
        server_info = json.loads(fetch(base, "/v1/info"))
    return runs, miss_rows, server_info


def _ratios(runs: dict[str, list[dict[str, Any]]], uvicorn_ok: bool) -> dict[str, float]:
    def paired(top: str, bottom: str) -> float:
        """The median over rounds of each round's ratio: the two were measured one after the other, so a slow
        stretch of the shared machine weighs on both."""
        return statistics.median(
            a["requests_per_s"]
            * (BIG * 8 if "MB_per_s" in a else 1)
            / (b["requests_per_s"] * (32 << 20 if "MB_per_s" in b else 1))
            for a, b in zip(runs[top], runs[bottom], strict=True)
        )

    ratios = {
        "json_1024_over_bare_healthz": paired("json count=1024 (cached)", "bare /healthz"),
        "bulk_bin_over_bare_body": paired(f"bin count={BIG} (cached)", "bare 32 MiB body"),
    }
    if uvicorn_ok:
        ratios["bare_healthz_ppj_layer_over_uvicorn"] = paired("bare /healthz", "uvicorn bare /healthz")
        ratios["bare_body_ppj_layer_over_uvicorn"] = statistics.median(
            a["requests_per_s"] / b["requests_per_s"]
            for a, b in zip(runs["bare 32 MiB body"], runs["uvicorn bare 32 MiB body"], strict=True)
        )
    return ratios


def _print_load(label: str, args: argparse.Namespace, rows: list[dict[str, Any]], ratios: dict[str, float]) -> None:
    print(
        f"\nppj serve on loopback, {label}; load from {rows[0]['client']}; {args.duration:g} s per scenario,"
        f" medians of {args.rounds} interleaved round(s)"
    )
    print("(a shared 2-core machine: the client, the server and other work compete for the CPUs; indicative only)\n")
    print(f"{'scenario':34} {'req/s':>10} {'p50 ms':>9} {'p99 ms':>9} {'MB/s':>9} {'errors':>7}")
    for r in rows:
        mbs = f"{r['MB_per_s']:9.0f}" if "MB_per_s" in r else f"{'':9}"
        print(
            f"{r['name']:34} {r['requests_per_s']:10.0f} {r['p50_ms']:9.2f} {r['p99_ms']:9.2f} {mbs} {r['non_2xx']:7d}"
        )
    print(
        "\nratios (median of the rounds' own ratios): cached json count=1024 / bare /healthz ="
        f" {ratios['json_1024_over_bare_healthz']:.2f}x;"
        f" bulk bin / bare 32 MiB body = {ratios['bulk_bin_over_bare_body']:.2f}x"
    )
    if "bare_healthz_ppj_layer_over_uvicorn" in ratios:
        print(
            f"server stack, bare app: this layer / uvicorn = {ratios['bare_healthz_ppj_layer_over_uvicorn']:.2f}x"
            f" (/healthz), {ratios['bare_body_ppj_layer_over_uvicorn']:.2f}x (32 MiB body)"
        )


def _print_misses(miss_rows: list[dict[str, Any]]) -> None:
    print(
        f"\n{'miss (new seed, bin), median of':34} {'miss ms':>9} {'hit ms':>9} {'miss-hit':>9} "
        f"{'core fresh':>11} {'core warm':>10}"
    )
    for m in miss_rows:
        name = f"count={m['count']} ({m['runs']} seeds)"
        print(
            f"{name:34} {m['miss_ms']:9.2f} {m['hit_ms']:9.2f} {m['miss_minus_hit_ms']:9.2f} "
            f"{m['core_fresh_ms']:11.2f} {m['core_warm_ms']:10.2f}"
        )
    print(
        "(core fresh: into new memory, whose pages fault in as for a new cache entry; core warm: into memory "
        "written before)"
    )


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    error = _settings_error(args)
    if error is not None:
        print(error, file=sys.stderr)
        return 2
    client = args.client if args.client != "auto" else ("wrk" if shutil.which("wrk") else "python")

    def load(url: str, connections: int) -> dict[str, Any]:
        if client == "wrk":
            return load_wrk(url, args.duration, connections, min(args.threads, connections))
        return load_python(url, args.duration, connections)

    info, label = describe_machine()
    label = args.machine or label
    scenarios, uvicorn_ok = _scenarios(args)
    runs, miss_rows, server_info = _measure(args, load, scenarios, uvicorn_ok)
    rows = [_median_row(runs[name]) for name, *_ in scenarios]
    ratios = _ratios(runs, uvicorn_ok)
    _print_load(label, args, rows, ratios)
    _print_misses(miss_rows)
    result = {
        "benchmark": "bench/http (ppj serve load)",
        "label": label,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "command": " ".join(["python", "bench/http/run.py", *(argv if argv is not None else sys.argv[1:])]),
        "settings": {
            "duration_s": args.duration,
            "rounds": args.rounds,
            "connections": args.connections,
            "client": client,
            "backend": args.backend,
        },
        "note": "loopback on a shared machine: client and server compete for the same CPUs",
        "machine": info,
        "server": {k: server_info[k] for k in ("version", "algorithm", "backend", "limits")},
        "load": rows,
        "ratios": ratios,
        "misses": miss_rows,
    }
    out = Path(args.json) if args.json else ROOT / "bench" / "results" / f"http-{label}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
