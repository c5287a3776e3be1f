"""SAD benchmark: the naive numpy int32 broadcast, cv2.batchDistance and scenefam's kernels,
on the same data in the same process, with medians and ratios.

W1  all-vs-all, 1800 views at 100 x 100 (scenefam uses the symmetry)
W2  a tracker step: 5 considered views x 360 rotations vs 100 memory views, 80 x 80,
    the rotations included in every timing
W3  10 focal views vs 25,703 views at 100 x 100

Run: .venv/bin/python benchmarks/bench_sad.py [--repeats 5] [--only W2] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import cv2
import numpy as np

import scenefam
from scenefam.kernels import available_kernels, cpu_features, run_sad


def timed(fn, repeats: int, *, warm_up: bool = True) -> tuple[float, object]:
    result = fn() if warm_up else None  # JIT compilation and first touch stay out of the timings
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def views(rng, n, size):
    return rng.integers(0, 10, (n, size, size), dtype=np.uint8)


def flat(stack):
    return np.ascontiguousarray(stack.reshape(stack.shape[0], -1))


def workloads(rng, only):
    if only in (None, "W1"):
        a = views(rng, 1800, 100)
        yield (
            "W1",
            "1800 x 1800 @ 100x100",
            1800 * 1800 * 10000,
            {
                "numpy": lambda: run_sad(flat(a), flat(a), symmetric=False, kernel="numpy"),
                "opencv": lambda: run_sad(flat(a), flat(a), symmetric=False, kernel="opencv"),
                "ours": lambda: scenefam.sad_all_pairs(a),
                "ours-avx2": lambda: scenefam.sad_all_pairs(a, kernel="avx2"),
            },
        )
    if only in (None, "W2"):
        considered, memory = views(rng, 5, 80), views(rng, 100, 80)
        angles = scenefam.angles_for_interval(1)
        index = scenefam.rotation_indices((80, 80), angles, geometry="polar")

        def naive_rotations():
            # np.take over the same index maps; the sentinel index reads an appended zero.
            padded = np.concatenate([flat(considered), np.zeros((5, 1), np.uint8)], axis=1)
            return np.take(padded, index, axis=1).reshape(5 * 360, 6400)

        def step(kernel):
            table = run_sad(naive_rotations(), flat(memory), symmetric=False, kernel=kernel)
            best = table.reshape(5, -1).argmin(axis=1)
            return table.reshape(5, -1)[np.arange(5), best]

        yield (
            "W2",
            "5 x 360 rotations vs 100 @ 80x80",
            5 * 360 * 100 * 6400,
            {
                "numpy": lambda: step("numpy"),
                "opencv": lambda: step("opencv"),
                "ours": lambda: (
                    scenefam.rotation_search(considered, memory, interval_deg=1, geometry="polar").familiarity
                ),
                "ours-avx2": lambda: (
                    scenefam.rotation_search(
                        considered, memory, interval_deg=1, geometry="polar", kernel="avx2"
                    ).familiarity
                ),
            },
        )
    if only in (None, "W3"):
        focal, everything = views(rng, 10, 100), views(rng, 25703, 100)
        yield (
            "W3",
            "10 vs 25,703 @ 100x100",
            10 * 25703 * 10000,
            {
                "numpy": lambda: run_sad(flat(focal), flat(everything), symmetric=False, kernel="numpy"),
                "opencv": lambda: run_sad(flat(focal), flat(everything), symmetric=False, kernel="opencv"),
                "ours": lambda: scenefam.sad_matrix(focal, everything),
                "ours-avx2": lambda: scenefam.sad_matrix(focal, everything, kernel="avx2"),
            },
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs of the fast paths (median)")
    parser.add_argument("--naive-repeats", type=int, default=3, help="timed runs of the numpy baseline")
    parser.add_argument("--only", choices=("W1", "W2", "W3"))
    parser.add_argument("--json", help="also write the results here")
    args = parser.parse_args()

    rng = np.random.default_rng(0)
    auto = scenefam.resolve_kernel("auto")
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"avx512bw={'avx512bw' in cpu_features()}, avx2={'avx2' in cpu_features()}; "
        f"cv2 {cv2.__version__} threads={cv2.getNumThreads()}; ours = {auto!r} (auto)"
    )
    rows = []
    for name, label, pairs, paths in workloads(rng, args.only):
        if "avx2" not in available_kernels():
            paths.pop("ours-avx2")
        results, times = {}, {}
        for path, fn in paths.items():
            naive = path == "numpy"  # nothing to compile: its timed runs need no warm-up
            times[path], results[path] = timed(fn, args.naive_repeats if naive else args.repeats, warm_up=not naive)
        for path in paths:
            if not np.array_equal(np.asarray(results[path]), np.asarray(results["numpy"])):
                raise SystemExit(f"{name}: {path} disagrees with the numpy reference")
        row = {
            "workload": name,
            "shape": label,
            "pairs": pairs,
            "seconds": times,
            "gpairs_per_s": {p: pairs / t / 1e9 for p, t in times.items()},
            "ours_vs_numpy": times["numpy"] / times["ours"],
            "ours_vs_opencv": times["opencv"] / times["ours"],
        }
        if "ours-avx2" in times:
            row["avx2_vs_opencv"] = times["opencv"] / times["ours-avx2"]
        rows.append(row)
        print(f"\n{name}  {label}  ({pairs / 1e9:.2f} G pixel pairs), median seconds:")
        for path, t in times.items():
            print(f"  {path:10s} {t:10.4f} s  {pairs / t / 1e9:8.1f} G pairs/s")
        print(
            f"  ratio ours/numpy  {row['ours_vs_numpy']:8.1f}x    ours/opencv {row['ours_vs_opencv']:6.2f}x"
            + (f"    portable avx2/opencv {row['avx2_vs_opencv']:5.2f}x" if "avx2_vs_opencv" in row else "")
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
