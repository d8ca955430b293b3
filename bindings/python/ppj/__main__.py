"""`python -m ppj` is the `ppj` command line."""

import sys

from ppj.cli import main

sys.exit(main())
