"""The registration point of ``ppj bench --accuracy``: every study, in the order it runs (a later one may read an
earlier one's result: the trade reads the integration error, the targets read both).

Adding a study is one line here: a module with ``STUDY = Study(...)`` (see ``ppj_bench.accuracy.study``) and its
``STUDY`` in this list; its section follows the others' in the report, its plots the others' plots.
"""

from __future__ import annotations

from ppj_bench.accuracy import (
    discrepancy,
    domains_study,
    exactness,
    frames_study,
    integration,
    padded_study,
    spectrum,
    targets,
    trade,
)
from ppj_bench.accuracy.study import Study

STUDIES: tuple[Study, ...] = (
    integration.STUDY,
    padded_study.STUDY,
    domains_study.DOMAINS,
    domains_study.CHECK,
    frames_study.STUDY,
    discrepancy.STUDY,
    exactness.STUDY,
    trade.STUDY,
    targets.STUDY,
    spectrum.STUDY,
)
