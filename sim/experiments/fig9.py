"""Fig 9: a route from the laboratory through the doorway into the corridor, its end hidden from its start."""

from __future__ import annotations

from pathlib import Path

from scenefam.tracking import RUN_COLUMNS, familiarity_threshold, route_from_waypoints
from sim.experiments.base import SurveyViews, nodes_xy, route_setup, run_agent
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots.maps import run_panel, save_maps

# (transect, point) waypoints on the lab_corridor lattice: the lab, the doorway, the corridor.
ROUTE = [(30, 5), (36, 10), (42, 8), (46, 7), (50, 7), (53, 10), (55, 15)]


def run(
    survey: SurveyViews, out: Path, *, resolutions=(10, 20, 40, 80), interval: float = 1.0, divisor: float = 4.0
) -> dict:
    """The meandering route from the laboratory through the doorway into the corridor, whose
    end is hidden from its start."""
    lat = survey.lattice
    route = route_from_waypoints(lat, ROUTE)
    rows, panels, outcome = [], [], {}
    survey.views_at(resolutions)  # all resolutions in one pass over the panoramas
    for n in resolutions:
        views, memory, source = route_setup(survey, route, n, interval=interval)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        result, (path, considered) = run_agent(
            source, lat, int(route.nodes[0]), float(route.bearings_deg[0]), threshold, max_steps=4 * len(route) + 100
        )
        outcome[n] = result.summary()
        rows.append((n, *result.row()))
        panels.append(
            run_panel(
                lat,
                source.table,
                nodes_xy(lat, route),
                [(path, considered, result.success)],
                f"Fig 9 {n}x{n}: {'success' if result.success else result.failure_mode}",
            )
        )
    save_maps(out / "fig9_maps.png", panels)
    write_csv(out / "results.csv", ["resolution", *RUN_COLUMNS], rows)
    lines = [
        f"Fig 9: lab_corridor, route t30 p5 -> doorway -> t55 p15 (end hidden by the wall), {interval:g} deg, "
        f"threshold {divisor:g}",
        *(
            f"{n}x{n}: {'success' if o['success'] else 'failed (' + str(o['failure_mode']) + ')'}, T = {o['T']}, "
            f"D = {o['D']:.1f} m, {o['steps']} steps"
            + ("" if o["success"] else f", ended {o['end_distance_m']:.1f} m from the end")
            for n, o in outcome.items()
        ),
        "paper: easily recapitulated, deviating only at some sharp turns",
    ]
    return {"runs": outcome, "lines": lines}


SPEC = Experiment(
    name="fig9",
    run=run,
    figure="fig9_maps.png",
    claim="A route whose end is hidden from its start (through the doorway) is recapitulated.",
    regions=None,
    # no reduced scale: a quick run runs it at the paper's (about 14 s alone) and judges its claims
    rows=(
        Row("success, 10x10", "runs/10/success", "recapitulated"),
        Row(
            "success, 40x40",
            "runs/40/success",
            "recapitulated",
            "recapitulated at every resolution",
            lambda r: all(v["success"] for v in r["runs"].values()),
        ),
    ),
)
