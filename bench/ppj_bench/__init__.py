"""ppj_bench: the benchmarks of ppj, run by ``ppj bench``.

``ppj bench`` times the C++ core (the ``ppj_core_bench`` program: the seed paper's Table 1 on this
machine) together with the Python peers a user would pick instead (scrambled Sobol from scipy,
numpy's random generator) and ``ppj.generate`` itself; ``ppj bench --accuracy`` measures what the
samples are worth (integration error, discrepancy, exactness, spectra). See bench/README.md.
"""

from ppj_bench.cli import main

__all__ = ["main"]
