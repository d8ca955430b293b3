"""``ppj bench --accuracy``: what the samples are worth, and what they cost. One module per study:

- ``integration``: RMSE over many seeds of the five integrands of the design's section 7, at N = 4^1..4^8, with the
  fitted log-log slope, for pj-1, pmj02-1, the published double/drand48 PJ loop, numpy random, plain jittered
  sampling (one sample per cell, a new set for each N) and scrambled Sobol;
- ``padded_study`` (over ``ppj_bench.padded``): 4D integrands on two pairs per sample, pj-1 and pmj02-1 padded as
  built against naive padding (another seed at the same index), random and 4D Sobol;
- ``domains_study`` (over ``ppj_bench.accuracy_4d``): integrands that couple two pairs (4D) and two sobol-1 domains
  (8D), for pj-1 and pmj02-1 padded, sobol-1, scipy's Sobol' d=4 / d=8 and random, every RMSE with its spread over
  sets of seeds and kurtosis; and the sobol-1 acceptance check over 4096 seeds;
- ``discrepancy``: L2-star at powers of 4 and at the prefixes between them, where plain jittered sampling, taken in
  its cell order, has no good prefixes;
- ``exactness``: stratification failures at 4^8..4^12 (the core program's --exactness mode);
- ``trade``: time per sample against error at N = 4^8 for every method, backend and dtype;
- ``targets``: the quality targets of pmj02-1 and padded dimensions, as measured;
- ``spectrum``: 256 samples beside the published loop's, and the radially averaged power spectra.

``sources`` makes the point sets, ``study`` says what a study is, ``studies`` lists them (the registration point:
one line per study), ``driver`` runs them and writes the JSON, the report and the plots.
"""

from ppj_bench.accuracy.driver import markdown, run
from ppj_bench.accuracy.sources import METHOD_LABELS

__all__ = ["METHOD_LABELS", "markdown", "run"]
