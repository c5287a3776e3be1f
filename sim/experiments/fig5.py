"""Fig 5: familiarity maps (contour and quiver) for a focal scene, a straight line and a three-turn path."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from scenefam.tracking import route_from_waypoints, route_memory
from sim.experiments.base import SurveyViews, nodes_xy
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots.maps import save_maps

# (transect, point) on the laboratory lattice.
FOCAL = (20, 22)
LINE = [(1, 20), (40, 20)]
TURNS = [(5, 5), (15, 5), (15, 12), (25, 12), (25, 20)]


def run(survey: SurveyViews, out: Path, *, resolution: int = 40, interval: float = 1.0) -> dict:
    """Familiarity maps (contour and quiver) for one focal scene, a straight line and a
    three-turn path; the share of route-adjacent arrows that point along the route."""
    lat = survey.lattice
    views = survey.views(resolution)
    panels, rows, summary = [], [], {}
    for name, memory, route in (
        ("focal", views[[lat.index(*FOCAL)]], None),
        ("line", None, route_from_waypoints(lat, LINE)),
        ("three_turns", None, route_from_waypoints(lat, TURNS)),
    ):
        if memory is None:
            memory = route_memory(views, route, geometry="polar")
        table = scenefam.quiver_map(views, memory, interval_deg=interval, geometry="polar")
        route_xy = nodes_xy(lat, route) if route is not None else lat.xy[[lat.index(*FOCAL)]]
        if route is not None:
            on = route.nodes
            err = np.abs((table.bearing_deg[on] - route.bearings_deg + 180) % 360 - 180)
            summary[name] = {
                "route_nodes": int(len(on)),
                "bearing_error_median_deg": float(np.median(err)),
                "within_45_deg": float(np.mean(err <= 45)),
            }
        else:
            focal = lat.index(*FOCAL)
            ranks = np.argsort(table.familiarity)
            neighbours = set(lat.neighbours(focal).tolist()) | {focal}
            summary[name] = {
                "best_9_are_focal_and_neighbours": int(len(neighbours & set(ranks[:9].tolist()))),
                "min_sad": int(table.familiarity.min()),
                "max_sad": int(table.familiarity.max()),
            }
        panels.append(
            {"lattice": lat, "table": table, "route_xy": route_xy, "title": f"Fig 5 {name} ({resolution}x{resolution})"}
        )
        rows += [
            (name, int(t), int(p), int(f), float(b))
            for t, p, f, b in zip(lat.transects, lat.points, table.familiarity, table.bearing_deg)
        ]
    save_maps(out / "fig5_maps.png", panels, ncols=3)
    write_csv(out / "results.csv", ["map", "transect", "point", "best_sad", "bearing_deg"], rows)
    lines = [
        f"Fig 5: familiarity maps at {resolution}x{resolution}, 10 levels, {interval:g} deg",
        f"focal scene (t{FOCAL[0]}, p{FOCAL[1]}): of the 9 most familiar nodes, "
        f"{summary['focal']['best_9_are_focal_and_neighbours']} are the focal node or its 8 neighbours "
        "(paper: the minimum is at the focal scene and its neighbours; a steep volcano)",
    ]
    for name in ("line", "three_turns"):
        s = summary[name]
        lines.append(
            f"{name}: on-route arrows within 45 deg of the route bearing {100 * s['within_45_deg']:.0f}% "
            f"(median error {s['bearing_error_median_deg']:.1f} deg); paper: a trough of familiarity along the route"
        )
    return {"summary": summary, "lines": lines}


SPEC = Experiment(
    name="fig5",
    run=run,
    figure="fig5_maps.png",
    claim="Familiarity falls steeply away from a focal scene and forms troughs along routes; arrows point along them.",
    # no reduced scale: a quick run runs it at the paper's (about 7 s alone) and judges its claims
    rows=(
        Row(
            "focal t20 p22: of the 9 most familiar, focal or neighbours",
            "summary/focal/best_9_are_focal_and_neighbours",
            "the minimum is at the focal scene",
            "the focal scene and its neighbours are the most familiar",
            lambda r: r["summary"]["focal"]["best_9_are_focal_and_neighbours"] >= 5,
        ),
        Row(
            "line route: share of on-route arrows within 45 deg",
            "summary/line/within_45_deg",
            "a trough along the route",
            "arrows point along the route",
            lambda r: r["summary"]["line"]["within_45_deg"] > 0.5,
        ),
    ),
)
