#!/usr/bin/env bash
# The main job: set up, then run scenefam's core demonstration into runs/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/scenefam demo -o runs/demo
