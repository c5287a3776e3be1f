"""Grid surveys and free trajectories: the poses a world's survey regions or a path make, at one
or several camera heights, rendered into a survey file by ``sim.render.jobs``."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from scenefam.lattice import Lattice
from sim.io.survey_file import COLUMNS
from sim.paths import CORNER_RADIUS_M, smooth_path
from sim.render.camera import half_turn
from sim.render.jobs import (  # noqa: F401  (the names surveys are rendered and refused by, as before)
    MAX_OUTPUT_BYTES,
    OutputLockedError,
    render_code_digest,
    render_poses,
)
from sim.render.workers import RenderWorkerError  # noqa: F401  (as before)
from worlds.check import survey_grid
from worlds.spec import World

MAX_TRAJECTORY_FRAMES = 200_000  # frames of one trajectory: about 2 hours of the paper's 30 fps video


def survey_lattice(world: World, regions: list[str] | None = None) -> Lattice:
    """The world's survey nodes (``worlds.survey_grid``: by region in spec order, each region
    transect-major; ``regions`` selects some by name) as a ``scenefam.Lattice``."""
    grid = survey_grid(world, regions)
    return Lattice(grid.transects, grid.points, pitch=grid.pitch, origin=grid.origin)


def node_waypoints(world: World, nodes, *, flag: str = "nodes") -> list[tuple[float, float]]:
    """The places (x, y) in metres of survey ``nodes`` (transect, point) of ``world``, each
    checked against its lattice; refused naming ``flag`` otherwise."""
    if world.survey is None:
        raise ValueError(f"{flag}: {world.name} has no survey lattice to name nodes on; give places in metres")
    lattice = survey_lattice(world)
    for t, p in nodes:
        try:
            lattice.index(t, p)
        except ValueError as exc:
            raise ValueError(f"{flag}: {exc} of {world.name}'s survey") from None
    (ox, oy), pitch = world.survey.origin, world.survey.pitch
    return [(round(ox + (p - 1) * pitch, 6), round(oy + (t - 1) * pitch, 6)) for t, p in nodes]


MAX_LEVELS = 64  # camera heights in one survey


def check_heights(world: World, heights, lattice: Lattice) -> tuple[float, ...]:
    """Survey heights as floats, each above the floor and below the ceiling of every indoor
    space a node of ``lattice`` stands in; refused naming ``heights`` otherwise."""
    from worlds.check import node_clearance

    try:
        values = tuple(float(h) for h in heights)
    except (TypeError, ValueError):
        raise ValueError(f"heights={heights!r} must be a list of camera heights in metres") from None
    if not 1 <= len(values) <= MAX_LEVELS or len(set(values)) < len(values):
        raise ValueError(f"heights={list(values)} must be 1 to {MAX_LEVELS} different camera heights in metres")
    clearance = node_clearance(world)
    for h in values:
        if not np.isfinite(h) or h < clearance:
            raise ValueError(f"heights: {h} m is below the floor (a camera stands at least {clearance:g} m above it)")
        for space in world.spaces:
            if space.outdoor or not any(space.contains(x, y) for x, y in lattice.xy):
                continue
            if h > space.height - clearance:
                raise ValueError(
                    f"heights: {h} m is above the ceiling of space {space.name!r} ({space.height} m, "
                    f"less {clearance:g} m of clearance)"
                )
    return values


def survey_nodes(world: World, regions: list[str] | None = None, *, heights=None) -> dict:
    """The node table of a grid survey: every lattice node at each of ``heights`` (None: the
    world's camera height), level by level, heading north, with where its region's rig stands
    (``rig_x``, ``rig_y``; NaN without one)."""
    from worlds.rig import survey_rig_origins

    lattice = survey_lattice(world, regions)
    levels = check_heights(world, [world.camera_height] if heights is None else heights, lattice)
    n = len(lattice)
    rig = survey_rig_origins(world, lattice.transects, lattice.points)
    one = {
        "rig_x": rig[:, 0],
        "rig_y": rig[:, 1],
        "transect": lattice.transects,
        "point": lattice.points,
        "x": lattice.xy[:, 0],
        "y": lattice.xy[:, 1],
        "heading": np.zeros(n),
        "time": np.full(n, np.nan),
        "direction": np.zeros(n, np.int8),
    }
    table = {k: np.concatenate([v] * len(levels)) for k, v in one.items()}
    table["z"] = np.repeat(np.asarray(levels, np.float64), n)
    _outside_closed_meshes(world, table)
    return table


def _outside_closed_meshes(world: World, table: dict) -> None:
    """Refuse nodes inside a closed body of the world's meshes: the camera there would render
    the body's inside, which no spec check of spaces and furniture sees."""
    if not world.meshes:
        return
    from worlds.mesh import inside_meshes

    inside = np.flatnonzero(inside_meshes(world, np.column_stack([table["x"], table["y"], table["z"]])))
    if len(inside):
        first = ", ".join(
            f"(transect {table['transect'][k]}, point {table['point'][k]}) at "
            f"[{table['x'][k]:.3f}, {table['y'][k]:.3f}, {table['z'][k]:g}]"
            for k in inside[:3]
        )
        raise ValueError(
            f"{len(inside)} survey node(s) of {world.name} lie inside a closed mesh body, first {first}; "
            "the camera would see only the body's inside (move the survey region or the mesh)"
        )


def survey(world: World, out_path, *, regions: list[str] | None = None, heights=None, **kwargs) -> Path:
    """Render every survey node of ``world`` (optionally some regions; at each of ``heights``,
    None: the world's camera height) into a survey file."""
    lattice_meta = (
        {"lattice": {"pitch": world.survey.pitch, "origin": list(world.survey.origin)}} if world.survey else {}
    )
    return render_poses(
        world,
        survey_nodes(world, regions, heights=heights),
        out_path,
        kind="survey",
        extra_metadata=lattice_meta,
        **kwargs,
    )


def path_length(waypoints, *, corner_radius: float = 0.0) -> float:
    """Length in metres of the path through ``waypoints`` (x, y), its corners rounded on
    ``corner_radius`` metres (0: the polyline)."""
    return smooth_path(waypoints, corner_radius=corner_radius).length


def trajectory_nodes(
    waypoints,
    *,
    camera_height: float,
    speed: float = 0.5,
    fps: float = 30.0,
    corner_radius: float = CORNER_RADIUS_M,
    wobble_deg: float = 0.0,
    wobble_hz: float = 0.5,
    both_directions: bool = False,
    seed: int = 0,
) -> dict:
    """Frames along the path through ``waypoints`` at ``speed`` m/s and ``fps`` frames/s,
    facing the direction of travel, its corners rounded on ``corner_radius`` metres (a cart
    turns; 0 keeps sharp corners), with an optional sinusoidal heading wobble of ``wobble_deg``
    at ``wobble_hz`` (phase from ``seed``). ``both_directions`` appends the run back: the run
    out's places in reverse order, facing exactly back (then its own wobble)."""
    for name, value in (("speed", speed), ("fps", fps)):
        if not 0 < value < np.inf:
            raise ValueError(f"{name}={value} must be a positive finite number")
    for name, value in (("wobble_deg", wobble_deg), ("wobble_hz", wobble_hz), ("corner_radius", corner_radius)):
        if not 0 <= value < np.inf:
            raise ValueError(f"{name}={value} must be a finite number >= 0")
    if wobble_deg > 180:
        raise ValueError(f"wobble_deg={wobble_deg} must be at most 180 (a swing either way of half a turn)")
    if wobble_hz > fps / 2:  # sampled above half the frame rate, the wobble aliases into other headings
        raise ValueError(f"wobble_hz={wobble_hz} must be at most half of fps={fps} (the frames could not show it)")
    pts = np.asarray(waypoints, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.isfinite(pts).all():
        raise ValueError(f"waypoints must be at least two finite (x, y) points in metres; got {pts.tolist()}")
    path = smooth_path(pts, corner_radius=corner_radius)
    length = path.length
    _report_shortening(pts, length, corner_radius)
    frames = (2 if both_directions else 1) * (length / (speed / fps) + 1)
    if not frames <= MAX_TRAJECTORY_FRAMES:
        raise ValueError(
            f"speed={speed} m/s at fps={fps} asks for {frames:,.0f} frames, above the limit "
            f"{MAX_TRAJECTORY_FRAMES:,} (sim.render.survey.MAX_TRAJECTORY_FRAMES): lower --fps or raise --speed"
        )
    columns = {c: [] for c in COLUMNS}
    s = np.arange(int(np.floor(path.length / (speed / fps) + 1e-9)) + 1) * (speed / fps)
    xy_out, heading_out = path.sample(s)
    t = s / speed
    for direction in (0, 1) if both_directions else (0,):
        # The run back stands where the run out stood, in reverse order, facing exactly back
        # (sim.render.camera.half_turn), so its renders are the run out's faces reordered.
        xy = xy_out if direction == 0 else xy_out[::-1]
        heading = heading_out if direction == 0 else half_turn(heading_out[::-1])
        phase = np.random.default_rng([seed, direction]).uniform(0, 2 * np.pi)
        heading = np.mod(heading + wobble_deg * np.sin(2 * np.pi * wobble_hz * t + phase), 360.0)
        n = len(s)
        for name, values in (
            ("transect", np.zeros(n)),
            ("point", np.zeros(n)),
            ("x", xy[:, 0]),
            ("y", xy[:, 1]),
            ("z", np.full(n, camera_height)),
            ("heading", heading),
            ("time", t),
            ("direction", np.full(n, direction)),
        ):
            columns[name].append(values)
    return {c: np.concatenate(v).astype(COLUMNS[c]) for c, v in columns.items()}


SHORTENING_REPORTED = 0.1  # a rounded path this share shorter than its waypoints' polyline is said


def _report_shortening(pts: np.ndarray, length: float, corner_radius: float) -> None:
    """Say when rounding the corners cuts the route short (a corner that turns back on itself
    cuts up to half of each run beside it), so a short trajectory is never a silent surprise."""
    polyline = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    if length < (1 - SHORTENING_REPORTED) * polyline:
        logging.getLogger(__name__).warning(
            "corners rounded on %g m make the path from (%.2f, %.2f) to (%.2f, %.2f) %.2f m long, against %.2f m "
            "through its %d waypoints (a corner that turns back cuts the runs beside it); give --corner-radius 0 "
            "for sharp corners",
            corner_radius,
            *pts[0],
            *pts[-1],
            length,
            polyline,
            len(pts),
        )


def render_trajectory(
    world: World,
    waypoints,
    out_path,
    *,
    speed: float = 0.5,
    fps: float = 30.0,
    corner_radius: float = CORNER_RADIUS_M,
    wobble_deg: float = 0.0,
    wobble_hz: float = 0.5,
    both_directions: bool = False,
    seed: int = 0,
    **kwargs,
) -> Path:
    """Render a free trajectory (the pushed-cart videos of the paper) into a survey file."""
    nodes = trajectory_nodes(
        waypoints,
        camera_height=world.camera_height,
        speed=speed,
        fps=fps,
        corner_radius=corner_radius,
        wobble_deg=wobble_deg,
        wobble_hz=wobble_hz,
        both_directions=both_directions,
        seed=seed,
    )
    meta = {
        "trajectory": {
            "waypoints": np.asarray(waypoints, float).tolist(),
            "speed": speed,
            "fps": fps,
            "corner_radius": corner_radius,
            "wobble_deg": wobble_deg,
            "wobble_hz": wobble_hz,
            "both_directions": both_directions,
            "seed": seed,
        }
    }
    return render_poses(world, nodes, out_path, kind="trajectory", extra_metadata=meta, **kwargs)
