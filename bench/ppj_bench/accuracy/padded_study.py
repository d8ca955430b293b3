"""Padded dimensions (``ppj_bench.padded``: 4D integrands on two pairs per sample) as a study of the run."""

from __future__ import annotations

from typing import Any

from ppj_bench import padded, report
from ppj_bench.accuracy.study import Context, Study, one_plot


def _run(context: Context) -> dict[str, Any] | None:
    return (
        padded.integration_4d(context.ppj, context.args.seeds, context.tick) if padded.available(context.ppj) else None
    )


STUDY = Study(
    key="padded",
    phase="padded dimensions",
    steps=lambda c: padded.steps(c.ppj, c.args.seeds),
    run=_run,
    section=lambda value: padded.markdown(value, report.table),
    plots=one_plot("accuracy-padded.png", lambda result, path: padded.plot(result["padded"], path)),
    images=("![padded dimensions: 4D error](accuracy-padded.png)",),
)
