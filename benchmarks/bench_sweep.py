"""The quick clutter study from nothing, in this process (serial) and on a Dask LocalCluster of
2 workers, in the same run, with identical tables; and Dask's cost per task against a direct
call (a task that does nothing, submitted and gathered one by one and in a batch).

Run: .venv/bin/python benchmarks/bench_sweep.py [--sweep clutter-study] [--tasks 200]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path


def _nothing(x):
    return x


def main() -> None:
    from sim.sweep.cluster import SERIAL
    from sim.sweep.engine import run_sweep
    from sim.sweep.spec import load_sweep

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", default="clutter-study")
    parser.add_argument("--tasks", type=int, default=200)
    args = parser.parse_args()
    sweep = load_sweep(args.sweep, quick=True)
    work = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    try:
        seconds = {}
        for name, scheduler, workers in (("serial", SERIAL, None), ("LocalCluster(2)", None, 2)):
            begin = time.perf_counter()
            run_sweep(sweep, work / name, scheduler=scheduler, workers=workers, progress=False, log=lambda _: None)
            seconds[name] = time.perf_counter() - begin
        same = (work / "serial" / "results.csv").read_bytes() == (work / "LocalCluster(2)" / "results.csv").read_bytes()
        assert same, "serial and LocalCluster tables differ"
        print(
            f"quick {sweep.name} from nothing ({len(sweep.clutter) * len(sweep.seeds)} surveys, "
            f"{sweep.n_runs()} runs): serial {seconds['serial']:.1f} s, LocalCluster(2) "
            f"{seconds['LocalCluster(2)']:.1f} s ({seconds['serial'] / seconds['LocalCluster(2)']:.2f}x); "
            "tables identical"
        )

        from distributed import Client, LocalCluster

        with (
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
            Client(cluster) as client,
        ):
            client.submit(_nothing, 0).result()  # workers warm
            one = []
            for k in range(args.tasks):
                begin = time.perf_counter()
                client.submit(_nothing, k, pure=False).result()
                one.append(time.perf_counter() - begin)
            begin = time.perf_counter()
            client.gather(client.map(_nothing, range(args.tasks), pure=False))
            batch = (time.perf_counter() - begin) / args.tasks
        direct = []
        for k in range(args.tasks):
            begin = time.perf_counter()
            _nothing(k)
            direct.append(time.perf_counter() - begin)
        print(
            f"per task ({args.tasks} tasks): direct call {statistics.median(direct) * 1e6:.2f} us, Dask one at a "
            f"time {statistics.median(one) * 1e3:.2f} ms (median), Dask batch {batch * 1e3:.3f} ms each"
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
