"""The quality targets of pmj02-1 and of padded dimensions, as this run measured them: the first section of the
report."""

from __future__ import annotations

from typing import Any

from ppj_bench import padded, report, seedstats
from ppj_bench.accuracy.study import Context, Study, fmt


def targets(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The quality targets of pmj02-1 and of padded dimensions, as measured by this run."""
    out: list[dict[str, Any]] = []
    per = result["integration"]["methods"]
    for name in ("pmj02-1", "pj-1", "sobol"):
        if name in per:
            gaussian = per[name]["gaussian"]
            out.append(
                {
                    "what": f"{name}: gaussian slope over N = 4^1..4^7",
                    "target": "<= -1.35" if name == "pmj02-1" else "(for comparison)",
                    "value": gaussian["slope_4^1..4^7"],
                    "unit": "",
                    "met": ("yes" if gaussian["slope_4^1..4^7"] <= -1.35 else "no") if name == "pmj02-1" else "",
                }
            )
            out.append(
                {
                    "what": f"{name}: gaussian RMSE at N = 4096",
                    "target": "<= 2.5e-6" if name == "pmj02-1" else "(for comparison)",
                    "value": gaussian["rmse_at_powers"]["4096"],
                    "stats": gaussian.get("stats_at_powers", {}).get("4096"),
                    "unit": "",
                    "met": ("yes" if gaussian["rmse_at_powers"]["4096"] <= 2.5e-6 else "no")
                    if name == "pmj02-1"
                    else "",
                }
            )
    pad = result.get("padded")
    if pad:
        for name in ("pj-1 padded", "pmj02-1 padded", "pj-1 naive", "pmj02-1 naive", "sobol-4d"):
            if name in pad["methods"]:
                ratio = pad["methods"][name][padded.PRIMARY]["ratio_to_random"]["4096"]
                target = name.endswith(" padded")
                out.append(
                    {
                        "what": f"{name}: {padded.PRIMARY} RMSE over random's at N = 4096",
                        "target": "< 0.4x" if target else "(for comparison)",
                        "value": ratio,
                        "unit": "x",
                        "met": ("yes" if ratio < 0.4 else "no") if target else "",
                    }
                )
    return out


def _measured(target: dict[str, Any]) -> str:
    """The figure, an RMSE with its spread over sets of seeds and its kurtosis where the run has them."""
    if target["unit"] == "x":
        return f"{target['value']:.3f}x"
    return seedstats.cell(target["stats"], absolute=True) if target.get("stats") else fmt(target["value"])


def section(rows: list[dict[str, Any]]) -> list[str]:
    if not rows:
        return []
    body = [[t["what"], t["target"], _measured(t), t["met"]] for t in rows]
    return [
        "## pmj02-1 and padded dimensions against their targets",
        "",
        report.table(["figure", "target", "measured", "met"], body),
        "",
    ]


def _run(context: Context) -> list[dict[str, Any]]:
    return targets(context.result)


STUDY = Study(key="targets", phase="targets", steps=lambda c: 0, run=_run, section=section, lead=True)
