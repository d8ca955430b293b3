"""The speed run of ``ppj bench``: core benchmark, peers, generate_many, ratios, files."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ppj_bench import core, frame_speed, machine, plots, report, speed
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

    # The float64 pass: 4^11 only, the cpu backend against the floors (a second core run).
    float64_pass = binary is not None and args.dtype == "float32" and max_level >= 11
    core_planned = len(counts) * runs + 9 if binary else 0  # the core's own count corrects this
    core_planned += runs if float64_pass else 0
    core_planned += runs if float64_pass else 0  # the float32 floor pass goes with it
    batches = 1 + len(speed.EXTRA_BATCHES)
    peer_units = 0 if args.no_peers else len(counts) * runs + (batches * runs if ppj is not None else 0)
    frame_units = frame_speed.runs_of(runs) if not args.no_peers and frame_speed.available(ppj, max_level) else 0
    progress = Progress(not args.no_progress, core_planned + peer_units + frame_units)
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
            if float64_pass:
                progress.phase("core benchmark, float64 at 4^11")
                float64_args = ["--dtype", "float64", "--runs", str(runs), "--counts", str(4**11)]
                float64_args += ["--methods", speed.FLOAT64_METHODS, "--no-e2e", "--no-one-time"]
                result["core_float64"], _ = core.run_timing(
                    binary,
                    float64_args,
                    lambda d, t: progress.follow(core_planned - 2 * runs + d, core_planned, core_planned),
                    progress.write,
                )
                # The floor pass: cpu and the floors alone at 4^11, so that the memset finds its 32 MiB in the
                # cache as it does in a loop of memsets (in the full run the other methods' traffic evicts them).
                progress.phase("core benchmark, the floor at 4^11")
                floor_args = ["--dtype", "float32", "--runs", str(max(runs, 15)), "--counts", str(4**11)]
                floor_args += ["--methods", speed.FLOAT64_METHODS, "--no-e2e", "--no-one-time"]
                result["core_floor"], _ = core.run_timing(
                    binary,
                    floor_args,
                    lambda d, t: progress.follow(core_planned - runs + min(d, runs), core_planned, core_planned),
                    progress.write,
                )
        if not args.no_peers:
            progress.phase("Python peers")
            result["peers"] = speed.run_peers(counts, runs, 1e-3, ppj, progress.tick)
            if ppj is not None:
                progress.phase("generate_many vs calls")
                result["generate_many"] = speed.batch_vs_loop(ppj, runs, progress.tick)
                result["batches"] = [
                    speed.batch_vs_loop(ppj, runs, progress.tick, algorithm=a, dimensions=d)
                    for a, d in speed.EXTRA_BATCHES
                ]
            if frame_units:
                progress.phase("a frame")
                result["frame"] = frame_speed.run(ppj, runs, progress.tick)
    finally:
        progress.close()
    result["ratios"] = speed.ratios(
        result.get("core"),
        result.get("peers", []),
        result.get("generate_many"),
        result.get("core_float64"),
        result.get("batches"),
        result.get("core_floor"),
    )

    json_path = directory / f"{label}.json"
    write_json(json_path, result)
    md_path = directory / f"{label}.md"
    frame_md = "\n" + frame_speed.markdown(result["frame"]) if result.get("frame") else ""
    md_path.write_text(report.speed_markdown(result, label) + frame_md + "\n", encoding="utf-8")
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
    if frame_md:
        print(frame_md)
    for path in written:
        print(f"wrote {path}")
    return 0
