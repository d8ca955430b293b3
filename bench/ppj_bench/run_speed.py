"""The speed run of ``ppj bench``: core benchmark, peers, generate_many, ratios, files."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ppj_bench import core, machine, plots, report, speed
from ppj_bench.common import Progress, import_ppj, results_dir, write_json


def run(args: argparse.Namespace, command: str) -> int:
    ppj = import_ppj()
    info = machine.describe(ppj)
    label = args.machine or machine.label(info)
    directory = results_dir(args.out_dir)
    max_level = args.max_level or (11 if args.quick else 12)
    runs = args.runs or (7 if args.quick else 9)
    counts = [4**k for k in range(2, max_level + 1)]
    binary = None if args.no_core else core.find(args.core_bench)

    core_planned = len(counts) * runs + 9 if binary else 0  # the core's own count corrects this
    peer_units = 0 if args.no_peers else len(counts) * runs + (runs if ppj is not None else 0)
    progress = Progress(not args.no_progress, core_planned + peer_units)
    result: dict[str, Any] = {
        "benchmark": "ppj bench",
        "label": label,
        "command": command,
        "machine": info,
        "core_bench": core.describe(binary) if binary else None,
    }
    try:
        if binary:
            progress.write(f"ppj bench: core benchmark: {binary}")
            progress.phase("core benchmark")
            core_args = ["--dtype", args.dtype, "--runs", str(runs), "--max-level", str(max_level)]
            if args.quick:
                core_args.append("--quick")
            result["core"], printed = core.run_timing(
                binary, core_args, lambda d, t: progress.follow(d, t, core_planned), progress.write
            )
            result["core_printed"] = printed
        if not args.no_peers:
            progress.phase("Python peers")
            result["peers"] = speed.run_peers(counts, runs, 1e-3, ppj, progress.tick)
            if ppj is not None:
                progress.phase("generate_many vs calls")
                result["generate_many"] = speed.batch_vs_loop(ppj, runs, progress.tick)
    finally:
        progress.close()
    result["ratios"] = speed.ratios(result.get("core"), result.get("peers", []), result.get("generate_many"))

    json_path = directory / f"{label}.json"
    write_json(json_path, result)
    md_path = directory / f"{label}.md"
    md_path.write_text(report.speed_markdown(result, label) + "\n", encoding="utf-8")
    written = [json_path, md_path]
    if not args.no_plots:
        written += plots.speed_plots(result, directory, label)
    if args.json:
        write_json(Path(args.json), result)
        written.append(Path(args.json))

    if result.get("core_printed"):
        lines = result["core_printed"].rstrip().splitlines()
        print("\n".join(line for line in lines if not line.startswith("wrote ")).rstrip())
        print()
    print(report.peers_markdown(result))
    print(report.ratios_markdown(result))
    for path in written:
        print(f"wrote {path}")
    return 0
