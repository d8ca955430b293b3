"""`python -m ppj_service [flags]`: the same as `ppj serve [flags]`."""

import sys

from .server import main

sys.exit(main(sys.argv[1:]))
