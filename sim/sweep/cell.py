"""A sweep's evaluation task: every row of one (landscape, resolution, levels) cell. Its code,
with the core's, keys the cells (``sim.sweep``), so it is kept apart from the engine and its
plots, whose changes must not redo a study."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

from sim.io.files import write_json
from sim.sweep.cluster import one_core_in_a_worker
from sim.sweep.spec import Sweep

COLUMNS = (
    "sweep",
    "kind",
    "world",
    "clutter",
    "dressing",
    "seed",
    "condition",
    "camera_height_m",
    "filter",
    "resolution",
    "levels",
    "route",
    "interval_deg",
    "divisor",
    "views",
    "heading_policy",
    "edge_policy",
    "model",
    "start_transect",
    "start_point",
    "success",
    "T",
    "D_m",
    "steps",
    "end_distance_m",
    "failure_mode",
    "reset_m",
    "resets",
    "route_nodes",
    "aliasing_index",
    "false_minimum_rate",
    "nearest_curve",
    "ridf_p50_deg",
    "ridf_depth",
    "missing",
)


#: The data dictionary: each column's meaning and unit (also in results.parquet's schema).
DESCRIPTIONS = {
    "sweep": ("the sweep's name", ""),
    "kind": ("'run' (one tracking run) or 'route' (measures along a route's training views)", ""),
    "world": ("the world, as axes.worlds names it", ""),
    "clutter": ("the world's clutter level (null: the spec's own)", "0..1"),
    "dressing": ("the world's dressing level (null: the spec's own)", "0..1"),
    "seed": ("the world's seed (clutter layout, textures)", ""),
    "condition": ("the light and height the views are tracked in ('base': the world's own; routes learn in it)", ""),
    "camera_height_m": ("the camera height the views are tracked at (routes learn at the world's)", "m"),
    "filter": ("the sensor's filter before equalisation (scenefam.filters)", ""),
    "resolution": ("sensor side N (views are N x N)", "pixels"),
    "levels": ("gray levels L of the views", ""),
    "route": ("the route's name", ""),
    "interval_deg": ("rotation search step (null on route rows)", "degrees"),
    "divisor": ("threshold divisor (null on route rows)", ""),
    "views": ("considered views per step, 1-5 (null on route rows)", ""),
    "heading_policy": ("after a step, face the best bearing or the step's direction (null on route rows)", ""),
    "edge_policy": ("what a run does when no considered view leads anywhere (null on route rows)", ""),
    "model": ("the familiarity model, with its options that differ from the defaults (null on route rows)", ""),
    "start_transect": ("the run's start node: transect, 1-based (null on route rows)", ""),
    "start_point": ("the run's start node: point, 1-based (null on route rows)", ""),
    "success": ("the run ended within 2 lattice points of the route's end (null on route rows)", ""),
    "T": ("views considered in the run: the paper's time proxy (null on route rows)", "views"),
    "D_m": ("sum over the chosen views of the distance to the nearest route node (null on route rows)", "m"),
    "steps": ("steps taken; T counts the views considered on the way (null on route rows)", "steps"),
    "end_distance_m": ("distance from where the run ended to the route's end (null on route rows)", "m"),
    "failure_mode": ("how a failed run ended (null for a success and on route rows)", ""),
    "reset_m": ("the distance from the route beyond which the agent is put back (null: never, and on route rows)", "m"),
    "resets": ("how often the run was put back on the route (null on route rows)", ""),
    "route_nodes": ("nodes on the route", "nodes"),
    "aliasing_index": ("Fig 11's aliasing index of the route's nearest-curve (null: see missing)", "SAD"),
    "false_minimum_rate": (
        "share of route views whose best match lies beyond their neighbours (null: see missing)",
        "0..1",
    ),
    "nearest_curve": ("mean SAD of route views against those k = 0..25 steps away (route rows)", "SAD"),
    "ridf_p50_deg": (
        "half-width of the RIDF of the tracked views at the route's nodes against the views learned there (route rows)",
        "degrees",
    ),
    "ridf_depth": ("1 - that RIDF's value at 0 degrees: how much of its dip remains (1: all; route rows)", "0..1"),
    "missing": ("why a value of this row is null where that is not plain from its kind", ""),
}


def cell_sensor(resolution: int, levels: int, filter_name: str = "none"):
    """The sensor an evaluation cell sees its landscape through (``prepare_views`` computes its
    views with the same one, so the cell finds them cached)."""
    import scenefam

    return scenefam.SensorConfig(resolution=resolution, levels=levels, filter=filter_name)


def evaluate_cell(landscape_path: str, memory_path: str, cell: dict, sweep: Sweep, cells_dir: str) -> int:
    """Task: every row of one evaluation cell, written to ``cells_dir/KEY.json``; returns the
    rows' count. Routes are learned from ``memory_path``'s views (the world's base survey) and
    tracked on ``landscape_path``'s (the same lattice under the cell's condition)."""
    import scenefam
    from scenefam.models import model_from_dict
    from scenefam.tracking import LandscapeSource, familiarity_threshold, route_from_waypoints, route_memory, track
    from sim.agents.caches import survey_table, survey_views
    from sim.io.survey_file import open_survey_file

    one_core_in_a_worker()
    land_cell = cell["landscape"]
    base = {
        "sweep": sweep.name,
        "world": land_cell["world"],
        "clutter": land_cell["clutter"],
        "dressing": land_cell["dressing"],
        "seed": land_cell["seed"],
        "condition": land_cell["condition"],
        "camera_height_m": land_cell["camera_height"],
        "filter": cell["filter"],
        "resolution": cell["resolution"],
        "levels": cell["levels"],
    }
    config = cell_sensor(cell["resolution"], cell["levels"], cell["filter"])
    rows = []
    with open_survey_file(memory_path) as learned_in:
        learned_views = survey_views(learned_in, config)
    with open_survey_file(landscape_path) as land:
        lattice = land.lattice()
        views = survey_views(land, config)
        if learned_views.shape != views.shape:
            raise ValueError(f"{memory_path} and {landscape_path} do not hold the same lattice")
        for spec_route in sweep.routes_of(land_cell["world"]):
            route = route_from_waypoints(lattice, list(spec_route.waypoints))
            memory = route_memory(learned_views, route, geometry=config.geometry)
            # the same places, each facing north, as learned and as tracked
            at = route.nodes
            ridf = scenefam.ridf(views[at], geometry=config.geometry, interval_deg=2.0, reference=learned_views[at])
            along = scenefam.sad_all_pairs(memory)
            curve = scenefam.nearest_curve(along, nearest=min(25, len(route) - 1))
            missing = []
            if math.isnan(curve.aliasing_index):
                missing.append("aliasing_index: the nearest-curve has no local minimum along this route")
            if len(route) < 4:
                missing.append(f"false_minimum_rate: a route of {len(route)} nodes (it needs 4)")
            rows.append(
                {
                    **base,
                    "kind": "route",
                    "route": spec_route.name,
                    "route_nodes": len(route),
                    "aliasing_index": None if math.isnan(curve.aliasing_index) else curve.aliasing_index,
                    "false_minimum_rate": scenefam.false_minimum_rate(along) if len(route) >= 4 else None,
                    "nearest_curve": [round(float(v), 3) for v in curve.mean],
                    "ridf_p50_deg": None if math.isnan(ridf.p50) else round(ridf.p50, 3),
                    "ridf_depth": round(1.0 - float(ridf.mean[0]), 4),
                    "missing": "; ".join(missing) or None,
                }
            )
            heading = float(route.bearings_deg[0])
            for record in sweep.models:
                model = model_from_dict(record)
                learned = model.learn(memory, geometry=config.geometry)
                thresholds = {d: familiarity_threshold(views, learned, divisor=d) for d in sweep.divisors}
                for interval in sweep.intervals:
                    table = survey_table(land, views, learned, config=config, interval_deg=interval)
                    source = LandscapeSource(lattice, table, route)
                    for divisor, threshold in thresholds.items():
                        for n_views, hp, ep, reset, start in itertools.product(
                            sweep.views,
                            sweep.heading_policies,
                            sweep.edge_policies,
                            sweep.reset_distances,
                            spec_route.starts,
                        ):
                            reset_m = None if reset == "never" else float(reset)
                            result = track(
                                source,
                                start=lattice.index(*start),
                                heading_deg=heading,
                                threshold=threshold,
                                views=n_views,
                                max_steps=sweep.max_steps,
                                heading_policy=hp,
                                edge_policy=ep,
                                reset_m=reset_m,
                            )
                            rows.append(
                                {
                                    **base,
                                    "kind": "run",
                                    "route": spec_route.name,
                                    "route_nodes": len(route),
                                    "interval_deg": interval,
                                    "divisor": divisor,
                                    "views": n_views,
                                    "heading_policy": hp,
                                    "edge_policy": ep,
                                    "model": model.label(),
                                    "start_transect": start[0],
                                    "start_point": start[1],
                                    "success": bool(result.success),
                                    "T": result.T,
                                    "D_m": round(result.D, 4),
                                    "steps": len(result.steps),
                                    "end_distance_m": round(result.end_distance, 4),
                                    "failure_mode": result.failure_mode,
                                    "reset_m": reset_m,
                                    "resets": result.resets,
                                }
                            )
    rows = [{c: row.get(c) for c in COLUMNS} for row in rows]
    write_json(Path(cells_dir) / f"{cell['key']}.json", {"key": cell["key"], "rows": rows})
    return len(rows)
