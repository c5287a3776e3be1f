"""The ant-route study's cells: a route's walk (its learned places and their panoramas) and one
(route, resolution, model, navigator, start) run. Its code keys the cells
(``sim.sweep.antroutes_engine``), so it is kept apart from the engine, the table and the plots,
whose changes must not redo a study."""

from __future__ import annotations

import numpy as np

from sim.sweep import resources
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


def drive(walk, camera, gl: str) -> dict:
    """Task: the walk of a route as the ant walked it (``walk``: where each view is kept and its
    heading, ``route_poses`` with ``run_config``), with each view's panorama rendered by this
    process's renderer."""
    xy, headings = walk
    live = resources.live_world(WORLD, camera, gl)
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
    reference = resources.reference_views(WORLD, camera, gl, seed=0, n=n, invert=invert)
    threshold = familiarity_threshold(reference, learned, divisor=divisor)
    live = resources.live_world(WORLD, camera, gl)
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


def _memory(route_sha: str, panoramas, n: int, invert: bool, camera) -> np.ndarray:
    """The walk's views at ``n``, kept for the route's other cells (one route at a time)."""
    key = ("memory", route_sha, resources.camera_key(camera))
    resources.forget("memory", keep=key)
    by_sensor = resources.kept(key, dict)
    if (n, invert) not in by_sensor:
        by_sensor[n, invert] = resources.sensor_views(panoramas, n, camera, invert=invert)
    return by_sensor[n, invert]
