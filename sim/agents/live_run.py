"""The tracker in a simulated room: learn a route by driving it through a world, then run the
paper's agent there live, rendering each considered view at continuous poses (the live
counterpart of ``scenefam track``, which answers from a survey's lattice)."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

import scenefam
from scenefam.tracking import TrackResult, familiarity_threshold, track
from sim.agents.sources import LiveSource, standing_room
from sim.io.routes import HEADING_SOURCES, RecordedRoute, bob_headings
from sim.paths import CORNER_RADIUS_M
from sim.render.camera import PanoramaCamera
from sim.render.live import LiveWorld
from sim.render.survey import trajectory_nodes
from worlds.spec import World

LEARN_EVERY_M = 0.127  # a training view every this many metres: the paper's survey pitch
THRESHOLD_SAMPLES = 200  # free places whose views stand for the paper's "surveyed views"
MAX_STEP_M = 10.0  # a step, a training spacing or a corner radius longer than this is no room's
MAX_LEARNED_VIEWS = 20_000  # a 2.5 km route at the paper's pitch; the paper's routes are metres long


@dataclasses.dataclass(frozen=True)
class RunConfig:
    """What a live run is set to (frozen, recorded with the run): the tracker's settings and
    how the route is learned and walked; the agent's state lives in the run itself."""

    # A live camera turns: its views at each turn are the turned panorama imaged again, not the
    # pixelated view rotated (docs/DESIGN.md, "The live agent"), so the sensor rotation mode.
    tracker: scenefam.TrackerConfig = scenefam.TrackerConfig(
        sensor=scenefam.SensorConfig(resolution=40, levels=10, rotation_mode="sensor"), max_steps=300
    )
    step_m: float = 0.127
    learn_every_m: float | None = LEARN_EVERY_M  # None: with learn_every_points instead
    # a recorded route's views at every this-many recorded points (BoB's RouteArdin: 10), instead
    # of every learn_every_m (which is then None)
    learn_every_points: int | None = None
    corner_radius_m: float = CORNER_RADIUS_M
    seed: int = 0
    # where learned views face (sim.io.routes.HEADING_SOURCES): "travel" and "route" for a recorded
    # route (waypoints face their direction of travel); "bob", BoB's segment headings, for any route
    route_headings: str = "travel"
    goal_m: float | None = None  # the goal's radius about the route's end; None: the paper's two pitches
    protocol: str | None = None  # the field's protocol these settings are (sim.protocols), or None

    def __post_init__(self):
        if self.route_headings not in HEADING_SOURCES:
            raise ValueError(
                f"route_headings={self.route_headings!r} is not allowed; choose one of: {', '.join(HEADING_SOURCES)}"
            )
        if not isinstance(self.tracker, scenefam.TrackerConfig):
            raise TypeError(f"tracker must be a scenefam.TrackerConfig; got {self.tracker!r}")
        if (self.learn_every_m is None) == (self.learn_every_points is None):
            raise ValueError(
                f"give learn_every_m or learn_every_points, one of them; got {self.learn_every_m!r} and "
                f"{self.learn_every_points!r}"
            )
        if self.learn_every_points is not None and (
            isinstance(self.learn_every_points, bool)
            or not isinstance(self.learn_every_points, int)
            or self.learn_every_points < 1
        ):
            raise ValueError(f"learn_every_points={self.learn_every_points!r} must be a whole number >= 1")
        if self.learn_every_points is not None and self.route_headings != "bob":
            raise ValueError(
                f"learn_every_points keeps BoB's places, which face BoB's headings (route_headings='bob'), not "
                f"{self.route_headings!r}"
            )
        for name in ("step_m", "learn_every_m"):
            value = getattr(self, name)
            if value is None and name == "learn_every_m":
                continue
            if not (isinstance(value, (int, float)) and 0 < value <= MAX_STEP_M):
                raise ValueError(f"{name}={value!r} must be a length in metres in (0, {MAX_STEP_M}]")
        if self.protocol is not None:
            from sim.protocols import protocol

            protocol(self.protocol)
        if self.goal_m is not None and not (
            isinstance(self.goal_m, (int, float))
            and not isinstance(self.goal_m, bool)
            and 0 < self.goal_m <= MAX_STEP_M
        ):
            raise ValueError(f"goal_m={self.goal_m!r} must be a radius in metres in (0, {MAX_STEP_M}], or None")
        if not (isinstance(self.corner_radius_m, (int, float)) and 0 <= self.corner_radius_m <= MAX_STEP_M):
            raise ValueError(f"corner_radius_m={self.corner_radius_m!r} must be a length in [0, {MAX_STEP_M}] metres")

    @property
    def sensor(self) -> scenefam.SensorConfig:
        return self.tracker.sensor

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "tracker": self.tracker.to_dict()}


@dataclasses.dataclass
class LearnedRoute:
    """The memory a drive along the route leaves: each view facing the direction of travel
    (then the learning walk's, if any, facing the goal; ``route_views`` counts the route's)."""

    views: np.ndarray
    xy: np.ndarray
    headings: np.ndarray
    route_views: int = 0


class _TimedWorld:
    """A LiveWorld that counts the time spent rendering and preprocessing views."""

    def __init__(self, live: LiveWorld):
        self.live, self.world, self.camera = live, live.world, live.camera
        self.seconds, self.views = 0.0, 0

    def view(self, x, y, heading, config):
        begin = time.perf_counter()
        out = self.live.view(x, y, heading, config)
        self.seconds += time.perf_counter() - begin
        self.views += 1
        return out

    def panorama(self, x, y, heading):
        begin = time.perf_counter()
        out = self.live.panorama(x, y, heading)
        self.seconds += time.perf_counter() - begin
        self.views += 1
        return out


def route_poses(world: World, route, run_config: RunConfig) -> tuple[np.ndarray, np.ndarray]:
    """Where the drive along ``route`` keeps a view, and its heading: every ``learn_every_m``
    along waypoints driven with rounded corners, or along a recorded route as it was walked.
    A route with a view the camera cannot take (outside the world, or inside its furniture or
    a mesh's closed body) is refused, naming the first such places."""
    if run_config.learn_every_points is not None:
        if not isinstance(route, RecordedRoute):
            raise ValueError(
                "learn_every_points keeps a recorded route's own points: give a route file, or learn waypoints "
                "every learn_every_m"
            )
        if len(route.xy) / run_config.learn_every_points + 1 > MAX_LEARNED_VIEWS:
            raise ValueError(
                f"a view at every {run_config.learn_every_points} of the route's {len(route.xy):,} points asks for "
                f"more than {MAX_LEARNED_VIEWS:,} learned views (sim.agents.live_run.MAX_LEARNED_VIEWS)"
            )
        xy, headings = route.poses(every_points=run_config.learn_every_points, headings=run_config.route_headings)
        return _standing(world, xy), headings
    if isinstance(route, RecordedRoute):
        length = route.length_m
    else:
        length = float(np.hypot(*np.diff(np.asarray(route, float), axis=0).T).sum())
    views = length / run_config.learn_every_m + 1
    if views > MAX_LEARNED_VIEWS:
        raise ValueError(
            f"a view every {run_config.learn_every_m:g} m (--learn-every) along the route's {length:,.1f} m asks for "
            f"{views:,.0f} learned views, above the limit {MAX_LEARNED_VIEWS:,} (sim.agents.live_run."
            "MAX_LEARNED_VIEWS): learn less often, or give a shorter route"
        )
    if isinstance(route, RecordedRoute):
        xy, headings = route.poses(every_m=run_config.learn_every_m, headings=run_config.route_headings)
    else:
        nodes = trajectory_nodes(
            route,
            camera_height=world.camera_height,
            speed=run_config.learn_every_m,
            fps=1.0,
            corner_radius=run_config.corner_radius_m,
        )
        xy, headings = np.column_stack([nodes["x"], nodes["y"]]), np.asarray(nodes["heading"])
        if run_config.route_headings == "bob":  # the field's headings, whatever the route is
            headings = bob_headings(xy)
    return _standing(world, xy), headings


def _standing(world: World, xy: np.ndarray) -> np.ndarray:
    """``xy``, each place checked to be one where the camera can stand (refused, naming them)."""
    free = standing_room(world)
    blocked = [k for k, p in enumerate(xy) if not free(tuple(p))]
    if blocked:
        places = ", ".join(f"({xy[k, 0]:.3f}, {xy[k, 1]:.3f})" for k in blocked[:3])
        raise ValueError(
            f"route: {len(blocked)} of its {len(xy)} learned views lie outside {world.name} or inside its "
            f"geometry, first at {places} m; the camera cannot stand there"
        )
    return xy


def learn_route(live: LiveWorld, route, run_config: RunConfig, *, progress: bool = True) -> LearnedRoute:
    """Drive the route (``route_poses``) and keep a view every ``learn_every_m``; a learning
    walk none of whose places is free is refused, not recorded as learned."""
    from tqdm import tqdm

    xy, headings = route_poses(live.world, route, run_config)
    route_views = len(xy)
    walk = run_config.tracker.learning_walk
    if walk is not None:  # the walk's places where the camera can stand, after the route's
        places, facing = walk.places(xy[-1])
        free = standing_room(live.world)
        keep = [k for k, p in enumerate(places) if free(tuple(p))]
        if not keep:
            raise ValueError(
                f"--learning-walk: none of its {len(places)} places {walk.radius_m:g} m round the route's end "
                f"lies where the camera can stand in {live.world.name}; give a smaller radius"
            )
        xy, headings = np.concatenate([xy, places[keep]]), np.concatenate([headings, facing[keep]])
    poses = tqdm(
        zip(xy, headings), total=len(xy), desc="learning the route", unit="view", delay=1.0, disable=not progress
    )
    views = np.stack([live.view(x, y, h, run_config.sensor) for (x, y), h in poses])
    return LearnedRoute(views, xy, headings, route_views)


def free_places(world: World, free, n: int, seed: int) -> np.ndarray:
    """``n`` places, uniform over the world's spaces, where ``free`` says the camera can stand."""
    rng = np.random.default_rng(seed)
    spaces = world.spaces
    areas = np.array([(s.max[0] - s.min[0]) * (s.max[1] - s.min[1]) for s in spaces])
    out = []
    for _ in range(100 * n):
        s = spaces[rng.choice(len(spaces), p=areas / areas.sum())]
        p = (rng.uniform(s.min[0], s.max[0]), rng.uniform(s.min[1], s.max[1]))
        if free(p):
            out.append(p)
            if len(out) == n:
                break
    return np.asarray(out)


def reference_panoramas(live, free, *, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``THRESHOLD_SAMPLES`` free places of the world and the panoramas there, facing north: what
    stands for the paper's surveyed views, rendered once and imaged at any sensor."""
    places = free_places(live.world, free, THRESHOLD_SAMPLES, seed)
    return places, np.stack([live.panorama(x, y, 0.0) for x, y in places])


def live_threshold(live, source: LiveSource, learned, tracker: scenefam.TrackerConfig, *, seed: int):
    """The threshold of a live run and the places it was measured at (``reference_panoramas``)."""
    places, panoramas = reference_panoramas(live, source.free, seed=seed)
    sampled = scenefam.views_from_panoramas(panoramas, tracker.sensor, elevation_deg=live.camera.elevation_deg)
    mapped = tracker.threshold_reference == "map_mean"
    threshold = familiarity_threshold(
        sampled,
        learned,
        divisor=tracker.divisor,
        reference=tracker.threshold_reference,
        familiarity=learned.search(sampled, interval_deg=tracker.interval_deg).familiarity if mapped else None,
    )
    return threshold, places


def run_live(
    world: World,
    route,
    *,
    start,
    run_config: RunConfig = RunConfig(),
    run_world: World | None = None,
    camera: PanoramaCamera = PanoramaCamera(),
    gl: str = "auto",
    video=None,
    video_max_frames: int = 600,
) -> tuple[TrackResult, dict]:
    """Learn ``route`` (waypoints (x, y) in metres, or a ``RecordedRoute``) by driving it in
    ``world``, then run the agent from ``start`` (x, y, heading) in ``run_world`` (default: the
    same world). Returns the result and a record of the run (memory, threshold, speeds). With
    ``video`` (a path), also the run's MP4: the plan, the familiarity monitor with the threshold,
    the current and best-matching views."""
    x0, y0, heading0 = (float(v) for v in start)
    target = run_world or world
    if not standing_room(target)((x0, y0)):
        raise ValueError(
            f"start ({x0:g}, {y0:g}) is outside every space of {target.name} or inside its geometry; "
            "the camera cannot stand there"
        )
    with LiveWorld(world, camera=camera, gl=gl) as teach:
        begin = time.perf_counter()
        learned = learn_route(teach, route, run_config)
        learn_seconds = time.perf_counter() - begin
    tracker = run_config.tracker
    begin = time.perf_counter()
    model = tracker.model.learn(learned.views, geometry=run_config.sensor.geometry)
    learn_seconds += time.perf_counter() - begin
    route_xy = learned.xy[: learned.route_views]
    with LiveWorld(target, camera=camera, gl=gl) as live:
        timed = _TimedWorld(live)
        source = LiveSource(
            timed,
            model,
            route_xy,
            config=run_config.sensor,
            interval_deg=tracker.interval_deg,
            step_m=run_config.step_m,
            route_headings=learned.headings[: learned.route_views],  # where a reset faces
            goal_m=run_config.goal_m,
        )
        threshold, places = live_threshold(timed, source, model, tracker, seed=run_config.seed)
        rendered_before, seconds_before = timed.views, timed.seconds
        begin = time.perf_counter()
        result = track(source, start=(x0, y0), heading_deg=heading0, threshold=threshold, **tracker.agent())
        run_seconds = time.perf_counter() - begin
        render = timed.seconds - seconds_before
        if video is not None:
            from sim.plots.video import write_live_video

            write_live_video(
                video,
                live=live,
                world=target,
                config=run_config.sensor,
                memory=learned.views,
                route_xy=route_xy,
                result=result,
                threshold=threshold,
                max_frames=video_max_frames,
            )
    record = {
        "config": run_config.to_dict(),
        "world": world.name,
        "run_world": target.name,
        **(
            {"route_file": route.source, "route_points": len(route.xy)}
            if isinstance(route, RecordedRoute)
            else {"waypoints": [list(map(float, w)) for w in route]}
        ),
        "start": [x0, y0, heading0],
        "memory_views": len(learned.views),
        "learning_walk_views": len(learned.views) - learned.route_views,
        "memory_bytes": model.nbytes,
        "threshold_sad": threshold,
        "threshold_samples": len(places),
        "learned_xy": learned.xy.round(4).tolist(),
        "learned_headings": learned.headings.round(3).tolist(),
        "seconds": {
            "learn": round(learn_seconds, 3),
            "run": round(run_seconds, 3),
            "render": round(render, 3),
            "match": round(run_seconds - render, 3),
        },
        "views_rendered": timed.views - rendered_before,
        "steps_per_second": round(len(result.steps) / run_seconds, 3) if run_seconds > 0 else None,
    }
    return result, record
