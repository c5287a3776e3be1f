#!/usr/bin/env bash
# The main job on the built-in laboratory: set up, then `scenefam reproduce --quick`, which
# renders the lab_corridor survey (reused when up to date), runs every figure of the paper (Figs 5, 7,
# 8 and 9 at the paper's scale, judging their claims; the others smaller) and writes
# runs/reproduce/report.html and report.md. Run again, it reuses everything.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh render video sweep
.venv/bin/scenefam reproduce --quick -o runs/reproduce
