"""The run of ``ppj bench --accuracy``: the context, every registered study in turn (``studies.STUDIES``), then the
JSON, the Markdown report and the plots."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import Any

from ppj_bench import core, machine, report
from ppj_bench.accuracy.sources import Sources
from ppj_bench.accuracy.studies import STUDIES
from ppj_bench.accuracy.study import Context
from ppj_bench.common import Progress, import_ppj, results_dir, write_json


def markdown(result: dict[str, Any], stem: str) -> str:
    """The report: the lead sections (the targets), every other study's section, then the plots."""
    out = [f"# ppj bench --accuracy: {result['label']}", "", report.environment(result), ""]
    for lead in (True, False):
        for study in STUDIES:
            if study.lead == lead and result.get(study.key):
                out += study.section(result[study.key])
    out += ["## Plots", ""]
    for study in STUDIES:
        for image in study.images:
            out += [image.format(stem=stem), ""]
    return "\n".join(out)


def _context(args: argparse.Namespace, ppj: Any) -> Context:
    info = machine.describe(ppj)
    try:
        binary: Path | None = core.find(args.core_bench)
    except core.CoreBenchError as error:
        print(f"ppj bench: {error}; the paper baseline, exactness and core timings are skipped", file=sys.stderr)
        binary = None
    return Context(ppj, binary, Sources(ppj, binary), args, args.machine or machine.label(info), info, lambda: None)


def _run_studies(context: Context) -> None:
    total = sum(study.steps(context) for study in STUDIES)
    progress = Progress(not context.args.no_progress, total, "ppj bench --accuracy")
    context.tick = progress.tick
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=UserWarning)  # scipy's balance warning for Sobol prefixes
        try:
            for study in STUDIES:
                progress.phase(study.phase)
                value = study.run(context)
                if value is not None:
                    context.result[study.key] = value
        finally:
            progress.close()


def _write(context: Context, directory: Path) -> list[Path]:
    result, label = context.result, context.label
    json_path = directory / f"{label}-accuracy.json"
    write_json(json_path, result)
    md_path = directory / f"{label}-accuracy.md"
    md_path.write_text(markdown(result, label) + "\n", encoding="utf-8")
    written = [json_path, md_path]
    if not context.args.no_plots:
        for study in STUDIES:
            if study.key in result:
                written += study.plots(context, directory)
    if context.args.json:
        write_json(Path(context.args.json), result)
        written.append(Path(context.args.json))
    return written


def run(args: argparse.Namespace, command: str) -> int:
    ppj = import_ppj()
    if ppj is None:
        print("ppj bench --accuracy: needs the ppj package", file=sys.stderr)
        return 1
    context = _context(args, ppj)
    directory = results_dir(args.out_dir)
    context.result.update(
        {"benchmark": "ppj bench --accuracy", "label": context.label, "command": command, "machine": context.info}
    )
    _run_studies(context)
    written = _write(context, directory)
    print(markdown(context.result, context.label).split("## Plots", 1)[0].rstrip())
    print()
    for path in written:
        print(f"wrote {path}")
    return 0
