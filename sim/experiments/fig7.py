"""Fig 7: the simple two-curve route from 56 starts at four resolutions."""

from __future__ import annotations

from pathlib import Path

from scenefam.tracking import RUN_COLUMNS, familiarity_threshold, route_from_waypoints
from sim.experiments.base import SurveyViews, nodes_xy, route_setup, run_agent, starts_outside_goal
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots.maps import run_panel, save_maps

# (transect, point) waypoints on the laboratory lattice.
ROUTE = [(6, 8), (10, 12), (14, 18), (17, 24), (22, 28), (28, 30), (33, 34), (37, 40)]
PAPER = {10: 39, 20: 40, 40: 35, 80: 34}  # successes of 56


def run(
    survey: SurveyViews,
    out: Path,
    *,
    resolutions=(10, 20, 40, 80),
    starts: int = 56,
    interval: float = 1.0,
    divisor: float = 4.0,
) -> dict:
    """The simple two-curve route from 56 evenly spaced starts at four resolutions."""
    lat = survey.lattice
    route = route_from_waypoints(lat, ROUTE)
    grid = starts_outside_goal(lat, route, starts)
    rows, panels, counts = [], [], {}
    survey.views_at(resolutions)  # all resolutions in one pass over the panoramas
    for n in resolutions:
        views, memory, source = route_setup(survey, route, n, interval=interval)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        runs = []
        for t, p in grid:
            result, (path, considered) = run_agent(source, lat, lat.index(t, p), 0.0, threshold)
            rows.append((n, t, p, *result.row()))
            runs.append((path, considered[:0], result.success))
        counts[n] = sum(r[3] for r in rows if r[0] == n)
        panels.append(
            run_panel(
                lat, source.table, nodes_xy(lat, route), runs, f"Fig 7 {n}x{n}: {counts[n]}/{len(grid)} reach the end"
            )
        )
    save_maps(out / "fig7_maps.png", panels)
    write_csv(
        out / "results.csv",
        ["resolution", "start_transect", "start_point", *RUN_COLUMNS],
        rows,
    )
    lines = [
        f"Fig 7: simple route, {len(grid)} starts, 10 levels, {interval:g} deg, threshold {divisor:g}",
        "resolution  ours       paper",
    ]
    for n in resolutions:
        paper = PAPER.get(n)
        lines.append(f"{n:4d}x{n:<4d}  {counts[n]:3d}/{len(grid)}     " + (f"{paper}/56" if paper else "-"))
    return {"successes": counts, "starts": len(grid), "lines": lines}


SPEC = Experiment(
    name="fig7",
    run=run,
    figure="fig7_maps.png",
    claim="A simple route is recovered from most of 56 start points at every resolution.",
    quick={"resolutions": (10, 20), "starts": 8},
    rows=(
        Row("successes, 10x10", "successes/10", "39", of="starts", paper_of=56),
        Row("successes, 20x20", "successes/20", "40", of="starts", paper_of=56),
        Row("successes, 40x40", "successes/40", "35", of="starts", paper_of=56),
        Row(
            "successes, 80x80",
            "successes/80",
            "34",
            "most starts succeed at every resolution",
            lambda r: all(v > r["starts"] / 2 for v in r["successes"].values()),
            of="starts",
            paper_of=56,
        ),
    ),
)
