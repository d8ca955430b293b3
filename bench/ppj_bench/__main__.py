"""``python -m ppj_bench``: the same as ``ppj bench``."""

import sys

from ppj_bench.cli import main

sys.exit(main(sys.argv[1:]))
