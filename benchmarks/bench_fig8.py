"""Fig 8 sweep benchmark: shared per-node tables (views once per resolution, one quiver table
per resolution and interval, shared by every threshold) beside naive per-run recomputation
(every run recomputes the views and memory, and every considered view is rotated through
360 degrees against the memory when the agent looks at it, as the paper's MATLAB did).
Both must give identical runs.

Run: .venv/bin/python benchmarks/bench_fig8.py --survey-file runs/lab_corridor.h5 [--resolutions 10,20,40,80]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import scenefam
from scenefam.tracking import LandscapeSource, familiarity_threshold, route_from_waypoints, route_memory, track
from sim.experiments import SurveyViews
from sim.experiments.fig8 import OU


class PerViewSource(LandscapeSource):
    """The naive source: no table; each considered view is searched when it is considered."""

    def __init__(self, lattice, views, memory, route, interval):
        empty = scenefam.RotationMatch(
            np.zeros(len(lattice), np.int32), np.zeros(len(lattice)), np.zeros(len(lattice), np.intp)
        )
        super().__init__(lattice, empty, route)
        self.views, self.memory, self.interval = views, memory, interval

    def evaluate(self, node):
        match = scenefam.rotation_search(
            self.views[node : node + 1], self.memory, interval_deg=self.interval, geometry="polar"
        )
        return float(match.familiarity[0]), float(match.bearing_deg[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--survey-file", default="runs/lab_corridor.h5")
    parser.add_argument("--resolutions", default="10,20,40,80")
    args = parser.parse_args()
    resolutions = [int(v) for v in args.resolutions.split(",")]
    intervals, divisors = (1, 2, 3, 4), (2, 3, 4, 5, 6)
    base = SurveyViews.load(args.survey_file, regions=("lab",))
    lat = base.lattice
    route = route_from_waypoints(lat, OU)
    start, heading = int(route.nodes[0]), float(route.bearings_deg[0])
    budget = 4 * len(route) + 100

    t0 = time.perf_counter()
    shared = {}
    survey = SurveyViews(lat, base.panoramas, base.world)
    for n in resolutions:
        views = survey.views(n)
        memory = route_memory(views, route, geometry="polar")
        mean = familiarity_threshold(views, memory, divisor=2) * 2
        for interval in intervals:
            table = scenefam.quiver_map(views, memory, interval_deg=interval, geometry="polar")
            source = LandscapeSource(lat, table, route)
            for d in divisors:
                r = track(source, start=start, heading_deg=heading, threshold=mean / d, max_steps=budget)
                shared[(n, interval, d)] = (r.success, r.T, round(r.D, 9), r.positions)
    t_shared = time.perf_counter() - t0

    t0 = time.perf_counter()
    naive = {}
    for n in resolutions:
        for interval in intervals:
            for d in divisors:
                views = SurveyViews(lat, base.panoramas, base.world).views(n)  # recomputed for every run
                memory = route_memory(views, route, geometry="polar")
                threshold = familiarity_threshold(views, memory, divisor=d)
                r = track(
                    PerViewSource(lat, views, memory, route, interval),
                    start=start,
                    heading_deg=heading,
                    threshold=threshold,
                    max_steps=budget,
                )
                naive[(n, interval, d)] = (r.success, r.T, round(r.D, 9), r.positions)
    t_naive = time.perf_counter() - t0

    runs = len(shared)
    same = all(shared[k][:3] == naive[k][:3] and shared[k][3] == naive[k][3] for k in shared)
    print(f"fig8 sweep: {runs} runs ({len(resolutions)} resolutions x 4 intervals x 5 thresholds), 'ou' route")
    print(f"shared tables      {t_shared:8.2f} s")
    print(f"naive per run      {t_naive:8.2f} s")
    print(f"ratio naive/shared {t_naive / t_shared:8.1f}x   identical runs: {same}")
    if not same:
        raise SystemExit("the two formulations disagree")


if __name__ == "__main__":
    main()
