#!/usr/bin/env bash
# The main job on the built-in laboratory: set up, render the lab_corridor survey (skipped when
# it is already there, resumed when it was cut short), then every experiment (about 15 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh video
.venv/bin/scenefam survey lab_corridor -o runs/lab_corridor.h5
for fig in fig3 fig4 fig5 fig7 fig8 fig9 fig10 fig11 clutter fig12; do
    .venv/bin/scenefam experiment "$fig" --landscape runs/lab_corridor.h5 -o "runs/lab/$fig"
done
echo "results: runs/lab/*/summary.txt, results.json, results.csv and maps (PNG)"
