"""Fig 8: the complex ou route over resolution x rotation interval x threshold."""

from __future__ import annotations

from pathlib import Path

from scenefam.tracking import RUN_COLUMNS, familiarity_threshold, route_from_waypoints, route_memory
from sim.experiments.base import SurveyViews, nodes_xy, route_setup, run_agent
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots.maps import run_panel, save_maps

# The "ou" in cursive across the lab's width (points 4-42), 98 lattice steps. The paper's
# routes are long: its Fig 6 route holds about 75 views and its fastest Fig 8 success took
# T = 160. The same letters at 1/1.6 this size (60 steps) let T = 70 win.
OU = [
    (27, 12),
    (24, 5),
    (17, 4),
    (11, 7),
    (9, 13),
    (12, 18),
    (19, 20),
    (25, 17),
    (28, 13),
    (25, 23),
    (16, 25),
    (11, 29),
    (14, 36),
    (20, 37),
    (28, 37),
    (32, 42),
]
PAPER = {10: 5, 20: 6, 40: 4, 80: 6}  # successes per resolution


def run(
    survey: SurveyViews, out: Path, *, resolutions=(10, 20, 40, 80), intervals=(1, 2, 3, 4), divisors=(2, 3, 4, 5, 6)
) -> dict:
    """The complex "ou" route over resolution x interval x threshold: success, T and D.
    Each (resolution, interval) table is computed once and shared by every threshold."""
    lat = survey.lattice
    route = route_from_waypoints(lat, OU)
    start, heading = int(route.nodes[0]), float(route.bearings_deg[0])
    rows, panels = [], []
    survey.views_at(resolutions)  # all resolutions in one pass over the panoramas
    shown = (intervals[0], 4 if 4 in divisors else divisors[0])  # the setting drawn on the maps
    for n in resolutions:
        views = survey.views(n)
        memory = route_memory(views, route, geometry="polar")
        mean = familiarity_threshold(views, memory, divisor=2) * 2  # the mean SAD: the resolution alone sets it
        for interval in intervals:
            _, _, source = route_setup(survey, route, n, interval=interval, memory=memory)
            for d in divisors:
                result, (path, considered) = run_agent(
                    source, lat, start, heading, mean / d, max_steps=4 * len(route) + 100
                )
                rows.append(
                    (
                        n,
                        interval,
                        d,
                        *result.row(),
                    )
                )
                if (interval, d) == shown:
                    panels.append(
                        run_panel(
                            lat,
                            source.table,
                            nodes_xy(lat, route),
                            [(path, considered, result.success)],
                            f"Fig 8 {n}x{n}, {interval} deg, threshold {d}: "
                            f"{'success' if result.success else result.failure_mode}",
                        )
                    )
    save_maps(out / "fig8_maps.png", panels)
    write_csv(
        out / "results.csv",
        ["resolution", "interval_deg", "threshold", *RUN_COLUMNS],
        rows,
    )
    per_n = {n: sum(r[3] for r in rows if r[0] == n) for n in resolutions}
    per_interval = {i: sum(r[3] for r in rows if r[1] == i) for i in intervals}
    lines = [
        f"Fig 8: 'ou' route, {len(rows)} runs ({len(resolutions)} resolutions x {len(intervals)} intervals x "
        f"{len(divisors)} thresholds)",
        "successes per resolution: "
        + ", ".join(f"{n}x{n} {per_n[n]} (paper {PAPER.get(n, '-')})" for n in resolutions),
        "successes per interval: "
        + ", ".join(f"{i} deg {per_interval[i]}" for i in intervals)
        + " (paper: none at 4 deg)",
    ]
    ok = [r for r in rows if r[3]]
    if ok:
        fastest = min(ok, key=lambda r: r[4])
        lines.append(
            f"fastest success: {fastest[0]}x{fastest[0]}, {fastest[1]} deg, threshold {fastest[2]}: T = "
            f"{fastest[4]}, D = {fastest[5]:.1f} m (paper: 40x40, 2 deg, threshold 2: T = 160, D = 23.2 m)"
        )
    return {"per_resolution": per_n, "per_interval": per_interval, "runs": len(rows), "lines": lines}


def _runs_per_resolution(record: dict) -> int:
    return record["runs"] // len(record["per_resolution"])


SPEC = Experiment(
    name="fig8",
    run=run,
    figure="fig8_maps.png",
    claim="A complex 'ou' route is recapitulated in some settings; none succeed at a 4 degree interval.",
    quick={"resolutions": (10,), "intervals": (2, 4), "divisors": (2, 4)},
    rows=(
        Row("successes, 10x10", "per_resolution/10", "5", of=_runs_per_resolution, paper_of=20),
        Row("successes, 20x20", "per_resolution/20", "6", of=_runs_per_resolution, paper_of=20),
        Row("successes, 40x40", "per_resolution/40", "4", of=_runs_per_resolution, paper_of=20),
        Row("successes, 80x80", "per_resolution/80", "6", of=_runs_per_resolution, paper_of=20),
        Row(
            "successes at a 4 degree interval",
            "per_interval/4",
            "0",
            "no success at 4 degrees",
            lambda r: r["per_interval"].get("4", 0) == 0,
        ),
    ),
)
