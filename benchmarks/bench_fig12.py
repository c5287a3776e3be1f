"""Fig 12 scan-rate benchmark: ten focal corridor scenes against every scene of the Fig 12
matrix (the lab_corridor survey plus every cached setting trajectory), as scene comparisons per
second, scenefam's kernel beside the naive numpy int32 broadcast on the same views.

Views are prepared first and not timed. Run after `scenefam experiment fig12`:
.venv/bin/python benchmarks/bench_fig12.py --survey-file runs/lab_corridor.h5 --cache runs/cache
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import scenefam
from scenefam.kernels import run_sad
from sim.experiments.corridors import CORRIDOR_SENSOR, file_views


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--survey-file", default="runs/lab_corridor.h5")
    parser.add_argument("--cache", default="runs/cache", help="folder of the fig12 trajectory files")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    config = scenefam.SensorConfig(**CORRIDOR_SENSOR)
    files = [Path(args.survey_file), *sorted(Path(args.cache).glob("*-all-*.h5"))]
    views = np.concatenate([file_views(f, config) for f in files])
    focal = views[np.random.default_rng(0).choice(len(views), 10, replace=False)]
    flat_f = np.ascontiguousarray(focal.reshape(10, -1))
    flat_v = np.ascontiguousarray(views.reshape(len(views), -1))
    print(
        f"{len(files)} files, {len(views)} scenes at {config.resolution}x{config.resolution}, 10 focal scenes; "
        f"kernel {scenefam.resolve_kernel()!r}"
    )
    ours = scenefam.sad_matrix(focal, views)
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        scenefam.sad_matrix(focal, views)
        times.append(time.perf_counter() - start)
    start = time.perf_counter()
    naive = run_sad(flat_f, flat_v, symmetric=False, kernel="numpy")
    t_naive = time.perf_counter() - start
    assert np.array_equal(ours, naive), "the kernels disagree"
    t_ours = statistics.median(times)
    comparisons = 10 * len(views)
    print(f"ours   {t_ours * 1e3:9.1f} ms  {comparisons / t_ours:14,.0f} scene comparisons/s")
    print(f"numpy  {t_naive * 1e3:9.1f} ms  {comparisons / t_naive:14,.0f} scene comparisons/s")
    print(f"ratio  {t_naive / t_ours:9.1f}x")


if __name__ == "__main__":
    main()
