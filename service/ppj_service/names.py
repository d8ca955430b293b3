"""The algorithms the service serves, in its texts (`ppj serve --help`, the OpenAPI document and /docs): always
every name of ppj.ALGORITHMS, each with its one-line description where the service has one."""

from __future__ import annotations

import ppj

#: What each sequence is, in a line (docs/ALGORITHM.md has the whole of it). A name without a line here is still
#: named in every text, alone.
DESCRIPTIONS = {
    "pj-1": "progressive jittered (every prefix 4^k stratified on the 2^k grid)",
    "pmj02-1": "a progressive (0,2)-sequence (Owen-scrambled Sobol', every prefix 2^m a (0,m,2)-net)",
    "sobol-1": "Owen-scrambled Sobol' in four-dimensional domains: pairs 2k and 2k + 1 of `dimensions` are one point of"
    " Sobol' dimensions 0..3 (every prefix 2^m a (t,m,4)-net, t <= 3), so integrands that couple two pairs converge at"
    " a QMC rate; pair 0 (and the answer without dimensions) is pmj02-1's",
}


def listed() -> str:
    """Every algorithm served, as text: `pj-1, pmj02-1`."""
    return ", ".join(ppj.ALGORITHMS)


def described() -> str:
    """Every algorithm served with its description: `pj-1: ...; pmj02-1: ...`."""
    return "; ".join(f"{name}: {DESCRIPTIONS[name]}" if name in DESCRIPTIONS else name for name in ppj.ALGORITHMS)
