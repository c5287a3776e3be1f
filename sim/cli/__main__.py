"""``python -m sim.cli``: the ``scenefam`` command, as the tests and benchmarks start it."""

import sys

from sim.cli import main

sys.exit(main())
