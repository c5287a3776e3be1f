"""One cell of the ant-route protocol study (``sim.experiments.antroutes_protocol``): a route
learned and followed under a field's protocol by every model, and its catchment measured. Its
code keys the cells, so it is kept apart from the study's summaries and plots, whose changes must
not redo a study."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

import scenefam
from scenefam.models import best_turns

ROUTE_COLUMNS = (
    "route",
    "length_m",
    "model",
    "success",
    "resets",
    "steps",
    "completed",
    "end_distance_m",
    "memory_bytes",
    "memory_views",
)
TIMING_COLUMNS = ("route", "model", "run_s", "learn_s")  # apart: they differ from run to run
CATCHMENT_COLUMNS = (
    "route",
    "model",
    "place",
    "offset_m",
    "side",
    "route_heading",
    "heading",
    "error_deg",
    "scan_heading",
    "scan_error_deg",
    "rejoin_heading",
    "rejoin_error_deg",
    "tied_turns",
    "vegetation_m",
)
# Three readings of a test point's recovered heading, one factor apart: the best turn over the whole
# circle against the route's heading there (BoB's vector field); the best within the protocol's
# scan about the route's heading, as the agent facing along the route would choose; and the
# whole circle's best against the bearing to the route a reset distance ahead (rejoining it).
READINGS = {"circle": "error_deg", "scan": "scan_error_deg", "rejoin": "rejoin_error_deg"}


def route_cell(route_file: str, task: dict) -> dict:
    """One route under ``task``'s protocol, every model: its rows, catchment points and timings
    (lists, as the cell's JSON keeps them). It renders with a renderer of its own, so it runs in
    any process: this one, or a Dask worker."""
    import worlds
    from scenefam.models import make_model
    from scenefam.tracking import track
    from sim.agents.live_run import route_poses
    from sim.agents.sources import LiveSource, standing_room
    from sim.io.routes import read_route
    from sim.protocols import protocol as named
    from sim.render.gl import in_process_gl
    from sim.render.live import LiveWorld

    preset = named(task["protocol"])
    world = worlds.load_world("antworld")
    if task["camera_height"] is not None:
        world = world.replace(camera_height=task["camera_height"])
    models = {
        name: make_model(d["name"], **{k: v for k, v in d.items() if k != "name"}) for name, d in task["models"].items()
    }
    base = preset.run_config()
    sensor, camera = preset.sensor, preset.panorama_camera()
    free = standing_room(world)
    path = Path(route_file)
    route = read_route(path)
    xy, headings = route_poses(world, route, base)
    rows, catchment, timings = [], [], []
    with LiveWorld(world, camera=camera, gl=in_process_gl(task["gl"])) as live:
        panoramas = np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)])
        memory = scenefam.views_from_panoramas(panoramas, sensor, elevation_deg=camera.elevation_deg)
        spacing = float(np.median(np.hypot(*np.diff(xy, axis=0).T)))  # the snapshots' spacing
        tests = _test_points(xy, headings, task["catchment_every_m"] / spacing, task["offsets_m"], free)
        clearance = _clearance(world)(np.array([p for p, *_ in tests]).reshape(-1, 2))
        turns = np.arange(0.0, 360.0, preset.interval_deg)  # the field's vector field: the whole circle
        seen = [
            scenefam.turned_views(live.panorama(x, y, 0.0), sensor, turns, elevation_deg=camera.elevation_deg)
            for (x, y), *_ in tests
        ]
        for name, model in models.items():
            begin = time.perf_counter()
            learned = model.learn(memory, geometry=sensor.geometry)
            learn_s = time.perf_counter() - begin
            tracker = preset.run_config(model).tracker
            source = LiveSource(
                live,
                learned,
                xy,
                config=sensor,
                interval_deg=preset.interval_deg,
                step_m=preset.step_m,
                route_headings=headings,
                goal_m=preset.goal_m,
            )
            begin = time.perf_counter()
            # the scanning agent moves whatever the familiarity: no threshold stops it
            result = track(source, start=tuple(xy[0]), heading_deg=headings[0], threshold=math.inf, **tracker.agent())
            run_s = time.perf_counter() - begin
            reached = max(source.route_progress(p) for p in result.positions)
            rows.append(
                [
                    path.stem,
                    round(route.length_m, 2),
                    name,
                    bool(result.success),
                    result.resets,
                    len(result.steps),
                    round((reached + 1) / len(xy), 3),
                    round(result.end_distance, 3),
                    int(learned.nbytes),
                    len(memory),
                ]
            )
            timings.append([path.stem, name, round(run_s, 2), round(learn_s, 3)])
            catchment += _catchment_points(
                spacing, path.stem, name, learned, model, preset, xy, headings, tests, seen, clearance, turns
            )
    return {"rows": rows, "catchment": catchment, "timings": timings}


def _catchment_points(spacing, stem, name, learned, model, preset, xy, headings, tests, seen, clearance, turns) -> list:
    """The catchment rows of one model on one route (snapshots ``spacing`` metres apart): each
    test point read three ways."""
    out = []
    ahead = max(1, int(round(preset.reset_m / spacing)))
    for (point, place, offset, side), views, clear in zip(tests, seen, clearance):
        route_heading = float(headings[place])
        scan = _scan_turns(turns, route_heading, preset.scan_deg)
        if learned.sequential:  # its score depends on its place in the route: the window there
            context = (place, model.window, math.inf)
            _, bearing, _ = learned.evaluate_turned(views, turns, context=context, ties="first")
            _, scan_bearing, _ = learned.evaluate_turned(views[scan], turns[scan], context=context, ties="first")
            tied = -1
        else:  # each turn scored once, for all three readings (Learned.evaluate_turned's rule)
            scores = learned.scores(views)
            bearing = float(best_turns(scores[None], turns, ties="first")[1][0])
            scan_bearing = float(best_turns(scores[scan][None], turns[scan], ties="first")[1][0])
            tied = int(np.sum(scores == scores.min()))  # turns sharing the whole circle's best score
        target = xy[min(place + ahead, len(xy) - 1)]
        rejoin = math.degrees(math.atan2(target[0] - point[0], target[1] - point[1])) % 360.0
        out.append(
            [
                stem,
                name,
                place,
                offset,
                side,
                round(route_heading, 1),
                bearing,
                round(_off(bearing, route_heading), 1),
                scan_bearing,
                round(_off(scan_bearing, route_heading), 1),
                round(rejoin, 1),
                round(_off(bearing, rejoin), 1),
                tied,
                round(float(clear), 3),
            ]
        )
    return out


def _clearance(world, *, above_m: float = 0.005):
    """A function from (n, 2) places to each one's horizontal distance to the nearest vegetation:
    the world's mesh triangles above ``above_m``, each sampled on a barycentric grid of sixths
    (28 points; a blade's sides are a few centimetres)."""
    from scipy.spatial import cKDTree

    from worlds.model import mesh_soups

    tris = np.concatenate([soup.triangles for _, soups in mesh_soups(world) for soup in soups])
    grid = np.array([(i, j, 6 - i - j) for i in range(7) for j in range(7 - i)], np.float64) / 6
    points = np.einsum("gk,tkd->tgd", grid, tris).reshape(-1, 3)
    tree = cKDTree(points[points[:, 2] > above_m][:, :2])

    def distance(places: np.ndarray) -> np.ndarray:
        return tree.query(places)[0] if len(places) else np.empty(0)

    return distance


def _off(a: float, b: float) -> float:
    """The angle between two bearings, 0..180 degrees."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _scan_turns(turns: np.ndarray, heading: float, scan_deg: float) -> np.ndarray:
    """Indices of ``turns`` (the whole circle in equal steps from 0) in the protocol's scan about
    ``heading``, in its order (``sim.agents.sources.scan_angles``, as the agent scans); the
    heading must lie on the turns' grid, as BoB's headings (whole 2 degrees) do."""
    from sim.agents.sources import scan_angles

    step = 360.0 / len(turns)
    at = scan_angles(heading, scan_deg, step) / step
    if not np.allclose(at, np.round(at)):
        raise ValueError(f"heading {heading:g} is not on the {step:g}-degree grid of the catchment's turns")
    return np.round(at).astype(np.intp) % len(turns)


def _test_points(xy, headings, every: float, offsets_m, free) -> list:
    """Places every ``every`` snapshots along the route, and points ``offsets_m`` to its left and
    right (0: the place itself), where the camera can stand: ((x, y), place, offset, side)."""
    step = max(1, int(round(every)))
    out = []
    for k in range(0, len(xy), step):
        for offset in offsets_m:
            for side in (0,) if offset == 0 else (-1, 1):
                b = math.radians(headings[k] + 90.0 * side)
                p = (float(xy[k, 0] + offset * math.sin(b)), float(xy[k, 1] + offset * math.cos(b)))
                if free(p):
                    out.append((p, k, float(offset), side))
    return out
