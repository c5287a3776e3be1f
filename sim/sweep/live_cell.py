"""The live study's cells: the seeded routes, a route's drive, and one (route, start, resolution,
agent) run. Its code keys the cells (``sim.sweep.live_engine``), so it is kept apart from the
engine, the table and the plots, whose changes must not redo a study."""

from __future__ import annotations

import math

import numpy as np

from sim.sweep import resources
from sim.sweep.cluster import one_core_in_a_worker

WORLD = "lab_corridor"  # the survey's world: the lab and the corridor beside it
ROOM = ((0.9, 1.0), (7.0, 6.2))  # where the routes run: the lab's floor clear of its casework, (x, y) min, max
REGIONS = ("lab",)  # the survey nodes the lattice agents step on
COLUMNS = (
    "route",
    "turns",
    "length_m",
    "resolution",
    "agent",
    "start",
    "success",
    "T",
    "D_m",
    "steps",
    "end_distance_m",
    "failure_mode",
    "budget_used",
)


def random_routes(world, count: int, *, seed: int, min_turns: int = 1, max_turns: int = 3) -> list[list[tuple]]:
    """``count`` seeded routes of ``min_turns`` to ``max_turns`` turns inside ``ROOM``: legs of
    1 to 3 m turning 45 to 135 degrees either way, every 5 cm of each leg where the camera can
    stand (clear of furniture by its clearance). The first k of ``count`` routes are the k routes
    of a smaller count."""
    from sim.agents.sources import standing_room

    free = standing_room(world)
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = ROOM
    routes: list[list[tuple]] = []
    for _ in range(2000 * count):
        if len(routes) == count:
            break
        turns = int(rng.integers(min_turns, max_turns + 1))
        point = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        heading = float(rng.uniform(0, 360))
        points, ok = [point], free(point)
        for leg in range(turns + 1):
            if leg:
                heading += float(rng.choice([-1, 1]) * rng.uniform(45, 135))
            length = float(rng.uniform(1.0, 3.0))
            b = math.radians(heading)
            end = (points[-1][0] + length * math.sin(b), points[-1][1] + length * math.cos(b))
            along = np.linspace(0, 1, max(2, int(length / 0.05)))
            ok = ok and x0 <= end[0] <= x1 and y0 <= end[1] <= y1
            ok = ok and all(
                free((points[-1][0] + t * (end[0] - points[-1][0]), points[-1][1] + t * (end[1] - points[-1][1])))
                for t in along
            )
            if not ok:
                break
            points.append((round(end[0], 3), round(end[1], 3)))
        if ok:
            routes.append([(round(x, 3), round(y, 3)) for x, y in points])
    if len(routes) < count:
        raise RuntimeError(f"found only {len(routes)} of {count} routes clear of the lab's furniture")
    return routes


def starts_off(route, count: int, *, offset_m: float = 0.3) -> list[tuple[float, float, float]]:
    """Starts ``offset_m`` off the route's first leg, left, right and behind its start, facing
    along that leg."""
    (xa, ya), (xb, yb) = route[:2]
    bearing = math.degrees(math.atan2(xb - xa, yb - ya)) % 360.0
    out = []
    for turn in (-90.0, 90.0, 180.0)[:count]:
        b = math.radians(bearing + turn)
        out.append((xa + offset_m * math.sin(b), ya + offset_m * math.cos(b), bearing))
    return out


def drive(waypoints, camera, gl: str) -> dict:
    """Task: the drive along ``waypoints`` (``RunConfig``'s defaults): where each view was kept,
    its heading, and its panorama, rendered with this process's renderer."""
    import worlds
    from sim.agents.live_run import RunConfig, route_poses

    world = worlds.load_world(WORLD)
    xy, headings = route_poses(world, waypoints, RunConfig())
    live = resources.live_world(WORLD, camera, gl)
    panoramas = np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)])
    return {"xy": xy, "headings": headings, "panoramas": panoramas}


def run_cell(cell: dict, driven: dict, settings: dict, camera, gl: str, survey_path: str | None) -> list:
    """Task: the row of one (route, start, resolution, agent) cell: the agent learns the drive's
    views at the cell's resolution and starts from the cell's start. A live agent renders with
    this process's renderer; a lattice agent steps on ``survey_path``'s lab nodes."""
    import scenefam
    from scenefam.models.base import TurnedTable
    from scenefam.tracking import LandscapeSource, familiarity_threshold, route_from_frames, track
    from sim.agents.live_run import RunConfig
    from sim.agents.sources import LiveSource

    one_core_in_a_worker()
    n, agent, start = cell["resolution"], cell["agent"], tuple(cell["start_pose"])
    interval, divisor = settings["interval_deg"], settings["divisor"]
    xy = driven["xy"]
    memory = resources.sensor_views(driven["panoramas"], n, camera)
    mode = "paper" if agent.endswith("paper_rotation") else "sensor"
    sensor = scenefam.SensorConfig(resolution=n, levels=10, rotation_mode=mode)
    tracker = scenefam.TrackerConfig(
        sensor=sensor, interval_deg=interval, divisor=divisor, max_steps=settings["max_steps"]
    )
    learned = tracker.model.learn(memory, geometry=sensor.geometry)
    if agent.startswith("lattice"):
        survey = _survey(survey_path)
        lat, views = survey.lattice, survey.views(n)
        if mode == "sensor":
            table = TurnedTable(learned, survey.panoramas, sensor, interval, survey.elevation_deg)
        else:
            table = learned.table(views, interval_deg=interval)
        source = LandscapeSource(lat, table, route_from_frames(lat, xy, driven["headings"]), route_xy=xy)
        threshold = familiarity_threshold(views, learned, divisor=divisor)
        nearest = int(np.argmin(np.hypot(lat.xy[:, 0] - start[0], lat.xy[:, 1] - start[1])))
        result = track(source, start=nearest, heading_deg=start[2], threshold=threshold, **tracker.agent())
    else:
        live = resources.live_world(WORLD, camera, gl)
        source = LiveSource(live, learned, xy, config=sensor, interval_deg=interval, step_m=RunConfig().step_m)
        reference = resources.reference_views(WORLD, camera, gl, seed=settings["seed"], n=n)
        threshold = familiarity_threshold(reference, learned, divisor=divisor)
        result = track(source, start=start[:2], heading_deg=start[2], threshold=threshold, **tracker.agent())
    return [
        cell["route"],
        cell["turns"],
        cell["length_m"],
        n,
        agent,
        cell["start"],
        bool(result.success),
        result.T,
        round(result.D, 3),
        len(result.steps),
        round(result.end_distance, 3),
        result.failure_mode,
        result.budget_used,
    ]


def _survey(path: str | None):
    if path is None:
        raise ValueError("a lattice agent steps on a survey's nodes: give the study a lab_corridor survey file")
    return resources.survey(path, REGIONS)
