"""`scenefam track` wall time, as a user meets it: the first call on a landscape (views not yet
cached beside it), a call on a new route (views cached, its per-node table not), the same
route again (both cached), 20 starts in one call, and the same 20 starts as 20 separate calls
(the only way before several starts per call). Every call is a fresh process, so start-up
(imports, numba's cached kernels) is counted. Each form's runs must agree.

Run: .venv/bin/python benchmarks/bench_track.py --survey-file runs/full4/cache/lab_corridor.h5 [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROUTE = "5,10;20,10;30,30"
STARTS = [f"{t},{p}" for t in (3, 8, 13, 18, 23) for p in (4, 16, 28, 40)]


def _call(landscape: Path, out: Path, starts: list[str], resolution: int) -> tuple[float, list]:
    argv = [
        sys.executable,
        "-m",
        "sim.cli",
        "track",
        str(landscape),
        "--route",
        ROUTE,
        "--resolution",
        str(resolution),
        "-o",
        str(out),
    ]
    for s in starts:
        argv += ["--start", s]
    begin = time.perf_counter()
    subprocess.run(argv, check=True, capture_output=True)
    seconds = time.perf_counter() - begin
    return seconds, [
        (r["start"], r["success"], r["T"], r["path"]) for r in json.loads((out / "track.json").read_text())["runs"]
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--survey-file", required=True, type=Path)
    parser.add_argument("--resolution", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_track_"))
    try:
        land = work / "land.h5"
        shutil.copy(args.survey_file, land)  # its own .views cache, so the cold call is cold
        cold, new_route, again, many, separate = [], [], [], [], []
        for k in range(args.repeats):
            shutil.rmtree(work / "land.h5.views", ignore_errors=True)
            cold.append(_call(land, work / f"c{k}", STARTS[:1], args.resolution)[0])
            for table in (work / "land.h5.views").glob("*-table-*.npz"):
                table.unlink()
            new_route.append(_call(land, work / f"n{k}", STARTS[:1], args.resolution)[0])
            again.append(_call(land, work / f"w{k}", STARTS[:1], args.resolution)[0])
            seconds, runs_many = _call(land, work / f"m{k}", STARTS, args.resolution)
            many.append(seconds)
        runs_separate, total = [], 0.0
        for j, start in enumerate(STARTS):
            seconds, runs = _call(land, work / f"s{j}", [start], args.resolution)
            total += seconds
            runs_separate += runs
        separate.append(total)
        assert runs_separate == runs_many, "one call with 20 starts and 20 calls disagree"
        print(
            f"scenefam track on {args.survey_file.name} at {args.resolution}x{args.resolution}, route {ROUTE} "
            f"(medians of {args.repeats}; 20 separate calls once)"
        )
        print(f"  1 start, nothing cached:     {statistics.median(cold):6.2f} s")
        print(f"  1 start, new route:          {statistics.median(new_route):6.2f} s  (views cached)")
        print(
            f"  1 start, same route again:   {statistics.median(again):6.2f} s  "
            f"({statistics.median(cold) / statistics.median(again):.1f}x faster than nothing cached)"
        )
        print(f"  20 starts in one call:       {statistics.median(many):6.2f} s")
        print(
            f"  20 starts as 20 calls:       {separate[0]:6.2f} s  "
            f"({separate[0] / statistics.median(many):.1f}x the one call); runs identical"
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
