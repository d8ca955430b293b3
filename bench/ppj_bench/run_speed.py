"""The speed run of ``ppj bench``: core benchmark, peers, generate_many, ratios, files."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ppj_bench import core, frame_speed, machine, plots, report, speed, speed_4d
from ppj_bench.common import Progress, import_ppj, results_dir, write_json


def _core_passes(
    args: argparse.Namespace, binary: Path, plan: dict[str, Any], progress: Progress, result: dict[str, Any]
) -> None:
    """The core program's runs: the full run, then (float32 to 4^11) the float64 pass and the floor pass."""
    runs, max_level, planned = plan["runs"], plan["max_level"], plan["core_planned"]
    progress.write(f"ppj bench: core benchmark: {binary}")
    progress.phase("core benchmark")
    core_args = ["--dtype", args.dtype, "--runs", str(runs), "--max-level", str(max_level)]
    if args.quick:
        core_args.append("--quick")
    result["core"], printed = core.run_timing(
        binary, core_args, lambda d, t: progress.follow(d, t, planned), progress.write
    )
    result["core_printed"] = printed
    if not plan["float64_pass"]:
        return
    progress.phase("core benchmark, float64 at 4^11")
    float64_args = ["--dtype", "float64", "--runs", str(runs), "--counts", str(4**11)]
    float64_args += ["--methods", speed.FLOAT64_METHODS, "--no-e2e", "--no-one-time"]
    result["core_float64"], _ = core.run_timing(
        binary,
        float64_args,
        lambda d, t: progress.follow(planned - 2 * runs + d, planned, planned),
        progress.write,
    )
    # The floor pass: cpu and the floors alone at 4^11, so that the memset finds its 32 MiB in the cache as it does
    # in a loop of memsets (in the full run the other methods' traffic evicts them).
    progress.phase("core benchmark, the floor at 4^11")
    floor_args = ["--dtype", "float32", "--runs", str(max(runs, 15)), "--counts", str(4**11)]
    floor_args += ["--methods", speed.FLOAT64_METHODS, "--no-e2e", "--no-one-time"]
    result["core_floor"], _ = core.run_timing(
        binary,
        floor_args,
        lambda d, t: progress.follow(planned - runs + min(d, runs), planned, planned),
        progress.write,
    )


def _python_passes(ppj: Any, plan: dict[str, Any], progress: Progress, result: dict[str, Any]) -> None:
    """The Python peers, then generate_many against separate calls (plain, then the other batches)."""
    runs = plan["runs"]
    progress.phase("Python peers")
    result["peers"] = speed.run_peers(plan["counts"], runs, 1e-3, ppj, progress.tick)
    if ppj is not None:
        progress.phase("generate_many vs calls")
        result["generate_many"] = speed.batch_vs_loop(ppj, runs, progress.tick)
        result["batches"] = [
            speed.batch_vs_loop(ppj, runs, progress.tick, algorithm=a, dimensions=d) for a, d in speed.EXTRA_BATCHES
        ]
    if speed_4d.available(ppj):
        progress.phase("four coordinates per sample")
        count = min(speed_4d.COUNT, 4 ** plan["max_level"])
        result["domains"] = speed_4d.run(ppj, speed.vulkan_available(ppj), runs, progress.tick, count)
    if plan["frame"]:
        progress.phase("a frame")
        result["frame"] = frame_speed.run(ppj, runs, progress.tick)


def _plan(args: argparse.Namespace, ppj: Any, binary: Path | None) -> dict[str, Any]:
    """The run's counts and runs, and the progress steps each part is planned to take."""
    max_level = args.max_level or (11 if args.quick else 12)
    runs = args.runs or (7 if args.quick else 9)
    counts = [4**k for k in range(2, max_level + 1)]
    # The float64 pass: 4^11 only, the cpu backend against the floors (a second core run).
    float64_pass = binary is not None and args.dtype == "float32" and max_level >= 11
    core_planned = len(counts) * runs + 9 if binary else 0  # the core's own count corrects this
    core_planned += runs if float64_pass else 0
    core_planned += runs if float64_pass else 0  # the float32 floor pass goes with it
    batches = 1 + len(speed.EXTRA_BATCHES)
    peer_units = 0 if args.no_peers else len(counts) * runs + (batches * runs if ppj is not None else 0)
    peer_units += speed_4d.steps(runs) if speed_4d.available(ppj) and not args.no_peers else 0
    frame = not args.no_peers and frame_speed.available(ppj, max_level)
    peer_units += frame_speed.runs_of(runs) if frame else 0
    return {
        "frame": frame,
        "max_level": max_level,
        "runs": runs,
        "counts": counts,
        "float64_pass": float64_pass,
        "core_planned": core_planned,
        "total": core_planned + peer_units,
    }


def _write(args: argparse.Namespace, result: dict[str, Any], directory: Path, label: str) -> list[Path]:
    json_path = directory / f"{label}.json"
    write_json(json_path, result)
    md_path = directory / f"{label}.md"
    domains = speed_4d.markdown(result["domains"], report.table) if result.get("domains") else ""
    frame = "\n" + frame_speed.markdown(result["frame"]) if result.get("frame") else ""
    md_path.write_text(report.speed_markdown(result, label) + "\n" + domains + frame, encoding="utf-8")
    written = [json_path, md_path]
    if not args.no_plots:
        written += plots.speed_plots(result, directory, label)
    if args.json:
        write_json(Path(args.json), result)
        written.append(Path(args.json))
    return written


def run(args: argparse.Namespace, command: str) -> int:
    ppj = import_ppj()
    info = machine.describe(ppj)
    label = args.machine or machine.label(info)
    directory = results_dir(args.out_dir)
    binary = None if args.no_core else core.find(args.core_bench)
    plan = _plan(args, ppj, binary)
    progress = Progress(not args.no_progress, plan["total"])
    result: dict[str, Any] = {
        "benchmark": "ppj bench",
        "label": label,
        "command": command,
        "machine": info,
        "core_bench": core.describe(binary) if binary else None,
    }
    try:
        if binary:
            _core_passes(args, binary, plan, progress, result)
        if not args.no_peers:
            _python_passes(ppj, plan, progress, result)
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
    written = _write(args, result, directory, label)
    if result.get("core_printed"):
        lines = result["core_printed"].rstrip().splitlines()
        print("\n".join(line for line in lines if not line.startswith("wrote ")).rstrip())
        print()
    print(report.peers_markdown(result))
    print(report.ratios_markdown(result))
    if result.get("domains"):
        print(speed_4d.markdown(result["domains"], report.table))
    if result.get("frame"):
        print(frame_speed.markdown(result["frame"]))
    for path in written:
        print(f"wrote {path}")
    return 0
