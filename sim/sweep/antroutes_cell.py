"""The ant-route study's cells: a route's walk (its learned places and their panoramas) and one
(route, resolution, model, navigator, start) run. Its code keys the cells
(``sim.sweep.antroutes_engine``), so it is kept apart from the engine, the table and the plots,
whose changes must not redo a study."""

from __future__ import annotations

import numpy as np

from sim.sweep.cluster import one_core_in_a_worker

WORLD = "antworld"
# An ant's eye 1 cm above the ground sees grass blades a few centimetres away change whole
# within a step of the lab's 12.7 cm: views are learned every 5 cm and the agent steps 5 cm.
LEARN_EVERY_M = 0.05
STEP_M = 0.05
COLUMNS = (
    "route",
    "length_m",
    "navigator",
    "model",
    "resolution",
    "start",
    "offset_m",
    "success",
    "completed",
    "T",
    "D_m",
    "steps",
    "end_distance_m",
    "failure_mode",
)


def run_config():
    """How a route is walked and followed: a view every ``LEARN_EVERY_M``, steps of ``STEP_M``."""
    from sim.agents.live_run import RunConfig

    return RunConfig(learn_every_m=LEARN_EVERY_M, step_m=STEP_M)


def drive(route, camera, gl: str) -> dict:
    """Task: the walk along ``route`` (a ``RecordedRoute``, as the ant walked it): where each view
    was kept, its heading, and its panorama, rendered with this process's renderer."""
    import worlds
    from sim.agents.live_run import route_poses

    xy, headings = route_poses(worlds.load_world(WORLD), route, run_config())
    live = _live_world(camera, gl)
    panoramas = np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)])
    return {"xy": xy, "headings": headings, "panoramas": panoramas}


def run_cell(cell: dict, driven: dict, settings: dict, camera, gl: str) -> list:
    """Task: the row of one cell: the cell's model learns the walk's views at its resolution, and
    its navigator follows the route from its start, rendering with this process's renderer; the
    threshold is measured on this process's reference views of the world."""
    import scenefam
    from scenefam.models import model_from_dict
    from scenefam.tracking import familiarity_threshold, track
    from sim.agents.sources import LiveSource

    one_core_in_a_worker()
    n, invert = cell["resolution"], settings["invert"]
    interval, divisor = settings["interval_deg"], settings["divisor"]
    xy = driven["xy"]
    sensor = scenefam.SensorConfig(resolution=n, levels=10, rotation_mode="sensor", invert=invert)
    tracker = scenefam.TrackerConfig(
        sensor=sensor,
        model=model_from_dict(cell["model"]),
        interval_deg=interval,
        divisor=divisor,
        max_steps=settings["max_steps"],
        navigator=cell["navigator"],
    )
    memory = _memory(cell["route_sha"], driven["panoramas"], n, invert, camera)
    learned = tracker.model.learn(memory, geometry=sensor.geometry)
    threshold = familiarity_threshold(_reference_views(camera, gl, n, invert), learned, divisor=divisor)
    live = _live_world(camera, gl)
    source = LiveSource(live, learned, xy, config=sensor, interval_deg=interval, step_m=STEP_M)
    x, y, heading = cell["start_pose"]
    result = track(source, start=(x, y), heading_deg=heading, threshold=threshold, **tracker.agent())
    reached = max(source.route_progress(p) for p in result.positions)
    return [
        cell["route"],
        cell["length_m"],
        cell["navigator"],
        cell["model_label"],
        n,
        cell["start"],
        cell["offset_m"],
        bool(result.success),
        round((reached + 1) / len(xy), 3),
        result.T,
        round(result.D, 3),
        len(result.steps),
        round(result.end_distance, 3),
        result.failure_mode,
    ]


def _views(panoramas, n: int, invert: bool, camera) -> np.ndarray:
    import scenefam

    sensor = scenefam.SensorConfig(resolution=n, levels=10, invert=invert)  # the rotation mode does not change a view
    return scenefam.views_from_panoramas(panoramas, sensor, elevation_deg=camera.elevation_deg)


# What one process keeps between its cells: its renderer, the reference views a threshold is
# measured on, and the last route's learned views. A Dask worker is such a process, and so is the
# one a serial study runs in (``close_resources`` ends it there).
_RESOURCES: dict = {}


def _live_world(camera, gl: str):
    import json

    import worlds
    from sim.render.gl import in_process_gl
    from sim.render.live import LiveWorld

    key = ("live", json.dumps(camera.to_dict(), sort_keys=True), gl)
    if key not in _RESOURCES:
        _RESOURCES[key] = LiveWorld(worlds.load_world(WORLD), camera=camera, gl=in_process_gl(gl))
    return _RESOURCES[key]


def _reference_views(camera, gl: str, n: int, invert: bool) -> np.ndarray:
    """The views at ``n`` of ``reference_panoramas`` (seed 0): the world's free places, facing north."""
    from sim.agents.live_run import reference_panoramas
    from sim.agents.sources import standing_room

    live = _live_world(camera, gl)
    key = ("reference", id(live))
    if key not in _RESOURCES:
        _RESOURCES[key] = (reference_panoramas(live, standing_room(live.world), seed=0)[1], {})
    panoramas, by_sensor = _RESOURCES[key]
    if (n, invert) not in by_sensor:
        by_sensor[n, invert] = _views(panoramas, n, invert, camera)
    return by_sensor[n, invert]


def _memory(route_sha: str, panoramas, n: int, invert: bool, camera) -> np.ndarray:
    """The walk's views at ``n``, kept for the route's other cells (one route at a time)."""
    import json

    route = (route_sha, json.dumps(camera.to_dict(), sort_keys=True))
    key = ("memory", route, n, invert)
    if key not in _RESOURCES:
        for old in [k for k in _RESOURCES if k[0] == "memory" and k[1] != route]:
            del _RESOURCES[old]
        _RESOURCES[key] = _views(panoramas, n, invert, camera)
    return _RESOURCES[key]


def close_resources() -> None:
    """Close this process's renderers and forget what its cells kept."""
    for value in _RESOURCES.values():
        close = getattr(value, "close", None)
        if close is not None:
            close()
    _RESOURCES.clear()
