"""Exactness: stratification failures at 4^8..4^12 (the core program's --exactness mode) for pj-1 on every backend,
the PJ loop in double and in naive float32, and the net test of pmj02-1."""

from __future__ import annotations

from typing import Any

from ppj_bench import core, report
from ppj_bench.accuracy.study import Context, Study


def exactness(context: Context) -> dict[str, Any] | None:
    result = None
    if context.binary is not None:
        result, _ = core.run_json_mode(context.binary, ["--exactness", "--seeds", "2" if context.quick else "4"])
    context.tick()
    return result


def section(exact: dict[str, Any]) -> list[str]:
    levels = None
    body = []
    for s in exact["subjects"]:
        if not s.get("available"):
            body.append([s["name"], "unavailable: " + s.get("reason", "")])
            continue
        levels = [lv["level"] for lv in s["levels"]]
        body.append([s["name"]] + [f"{lv['failures']} / {lv['duplicated_per_seed']:.1f}" for lv in s["levels"]])
    if not levels:
        return []
    return [
        f"## Exactness: stratification failures at the prefixes 4^k ({exact['seeds']} sequences each)",
        "",
        "Each cell: cells of the 2^k x 2^k grid not holding exactly one sample, summed over the sequences "
        "/ duplicated cells per sequence. The seed paper's summary reports about 1, 8, 62, 534 duplicated "
        "cells at 4^8..4^11 for PJ written in float32.",
        "",
        report.table(["method"] + [f"4^{k}" for k in levels], body),
        "",
    ]


STUDY = Study(key="exactness", phase="exactness", steps=lambda c: 1, run=exactness, section=section)
