"""The model-comparison study's cells: one (model, resolution), trained and run on the study's
rendered inputs (the lab survey, the lab rearranged, Fig 10's cart path months later, two
corridors). Its code keys the cells (``sim.sweep.models_engine``), so it is kept apart from the
engine, the table and the plots, whose changes must not redo a study."""

from __future__ import annotations

import time

import numpy as np

from sim.sweep import resources
from sim.sweep.cluster import one_core_in_a_worker

CORRIDORS = ("glc_f2", "brooks_walk")  # the paper's most alias-prone corridor, and its outdoor walkway
COLUMNS = (
    "model",
    "resolution",
    "memory_views",
    "memory_bytes",
    "fig7_successes",
    "fig7_starts",
    "fig7_T_mean",
    "fig7_D_mean_m",
    "rearranged_successes",
    "rearranged_D_mean_m",
    "fig10_success",
    "fig10_T",
    "fig10_D_m",
    *(f"{c}_{k}" for c in CORRIDORS for k in ("aliasing_index", "false_minimum_rate")),
)
TIMING_COLUMNS = ("learn_s", "query_views_per_s")  # apart from the table: they differ from run to run


def run_cell(cell: dict, inputs: dict, settings: dict) -> list:
    """Task: one model at one resolution: its row (``COLUMNS``), then its timings
    (``TIMING_COLUMNS``). Routes are
    learned from ``inputs["survey"]``'s lab views and followed there and on
    ``inputs["moved"]``'s (the lab rearranged); the cart memory is ``inputs["cart"]``'s frames,
    followed on the survey; aliasing is scored on each of ``inputs["corridors"]``."""
    import scenefam
    from scenefam.models import model_from_dict
    from scenefam.tracking import LandscapeSource, familiarity_threshold, route_from_frames, route_memory, track
    from sim.agents.setup import same_lattice

    one_core_in_a_worker()
    n, invert = cell["resolution"], settings["invert"]
    interval, divisor, max_steps = settings["interval_deg"], settings["divisor"], settings["max_steps"]
    survey, moved = resources.survey(inputs["survey"]), resources.survey(inputs["moved"])
    same_lattice(survey.lattice, moved.lattice, "the lab survey", "the rearranged lab's survey")
    lat = survey.lattice
    route, grid = _route(survey, cell["route"], settings["starts"])
    frame_panos, frame_xy, frame_heading = _cart(inputs["cart"])
    config = scenefam.SensorConfig(resolution=n, levels=10, geometry="polar", invert=invert)
    views, moved_views = survey.views(n, invert=invert), moved.views(n, invert=invert)
    memory = route_memory(views, route, geometry="polar")
    cart_memory = scenefam.views_from_panoramas(frame_panos, config, elevation_deg=survey.elevation_deg)
    probe = views[:: max(1, len(views) // 64)][:64]
    model = model_from_dict(cell["model"])
    begin = time.perf_counter()
    learned = model.learn(memory, geometry="polar")
    learn_s = time.perf_counter() - begin
    begin = time.perf_counter()
    learned.search(probe, interval_deg=interval)
    query = len(probe) / (time.perf_counter() - begin)
    runs = _runs(learned, lat, views, route, grid, interval, divisor, max_steps)
    moved_runs = _runs(learned, lat, moved_views, route, grid, interval, divisor, max_steps)
    cart_learned = model.learn(cart_memory, geometry="polar")
    cart = route_from_frames(lat, frame_xy, frame_heading)
    source = LandscapeSource(lat, cart_learned.table(views, interval_deg=interval), cart, route_xy=frame_xy)
    cart_run = track(
        source,
        start=int(cart.nodes[0]),
        heading_deg=float(frame_heading[0]),
        threshold=familiarity_threshold(views, cart_learned, divisor=divisor),
        views=3,
        max_steps=max_steps,
    )
    aliasing = {c: _aliasing(model, _corridor_views(inputs["corridors"][c], config)) for c in CORRIDORS}
    record = {
        "model": cell["model_label"],
        "resolution": n,
        "memory_views": len(memory),
        "memory_bytes": int(learned.nbytes),
        "fig7_successes": sum(r.success for r in runs),
        "fig7_starts": len(grid),
        "fig7_T_mean": round(float(np.mean([r.T for r in runs])), 1),
        "fig7_D_mean_m": round(float(np.mean([r.D for r in runs])), 3),
        "rearranged_successes": sum(r.success for r in moved_runs),
        "rearranged_D_mean_m": round(float(np.mean([r.D for r in moved_runs])), 3),
        "fig10_success": bool(cart_run.success),
        "fig10_T": cart_run.T,
        "fig10_D_m": round(cart_run.D, 3),
        **{f"{c}_{k}": v for c, a in aliasing.items() for k, v in a.items()},
    }
    return [*(record[c] for c in COLUMNS), round(learn_s, 4), round(query, 1)]


def _runs(learned, lat, views, route, grid, interval, divisor, max_steps):
    from scenefam.tracking import LandscapeSource, familiarity_threshold, track

    source = LandscapeSource(lat, learned.table(views, interval_deg=interval), route)
    threshold = familiarity_threshold(views, learned, divisor=divisor)
    return [
        track(source, start=lat.index(t, p), heading_deg=0.0, threshold=threshold, max_steps=max_steps) for t, p in grid
    ]


def _aliasing(model, scenes: np.ndarray) -> dict:
    """Row i: a memory of scene i alone scoring every scene (scenes as they stand): the nearest-25
    curve's aliasing index and the false-minimum rate, as Fig 11 reads them from SAD."""
    import scenefam

    matrix = np.stack([model.learn(scenes[i : i + 1], geometry="polar").scores(scenes) for i in range(len(scenes))])
    curve = scenefam.nearest_curve(matrix, nearest=min(25, len(scenes) - 1))
    return {
        "aliasing_index": None if np.isnan(curve.aliasing_index) else round(float(curve.aliasing_index), 2),
        "false_minimum_rate": round(scenefam.false_minimum_rate(matrix), 3),
    }


def _route(survey, waypoints, starts: int):
    """Fig 7's route on the survey's lattice and its ``starts`` starts outside the goal."""
    from scenefam.tracking import route_from_waypoints
    from sim.experiments.base import starts_outside_goal

    route = route_from_waypoints(survey.lattice, [tuple(p) for p in waypoints])
    return route, starts_outside_goal(survey.lattice, route, starts)


def _cart(path: str):
    """The cart path's panoramas, places and headings."""

    def read():
        from sim.io.survey_file import open_survey_file

        with open_survey_file(path) as traj:
            xy = np.column_stack([traj.nodes["x"], traj.nodes["y"]])
            return traj.panoramas[()], xy, np.asarray(traj.nodes["heading"])

    return resources.kept(resources.file_key("cart", path), read)


def _corridor_views(path: str, config) -> np.ndarray:
    from sim.experiments.corridors import file_views

    key = (*resources.file_key("corridor", path), config.resolution, config.invert)
    return resources.kept(key, lambda: file_views(path, config))
