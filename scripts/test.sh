#!/usr/bin/env bash
# The tests: set up with the dev extra and the pyrender renderer, then run the whole suite in two
# tiers (or pytest with the arguments given).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh dev pyrender
if [ $# -eq 0 ]; then
    # The fast tier first (the core, worlds and specs, no GL needed: about 20 s), then the
    # tests that render, start clusters or browsers, or run whole experiments.
    .venv/bin/python -m pytest -m "not render and not slow"
    .venv/bin/python -m pytest -m "render or slow"
else
    .venv/bin/python -m pytest "$@"
fi
