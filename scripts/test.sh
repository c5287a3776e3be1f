#!/usr/bin/env bash
# The tests: set up with the dev extra and the pyrender backend, then run the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh dev pyrender
.venv/bin/python -m pytest "$@"
