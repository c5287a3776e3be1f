"""The tracking agent's two view sources on the sim side: a landscape file (views at lattice
nodes, via the core's per-node table) and a live world rendered at continuous poses."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import logging
import os
import zipfile
from pathlib import Path

import numpy as np

import scenefam
from scenefam.config import TrackerConfig
from scenefam.models import Learned, PerfectMemory
from scenefam.models.perfect import PerfectLearned
from scenefam.rotation import angles_for_interval
from scenefam.tracking import LandscapeSource, Route, familiarity_threshold, octant_step, training_memory
from sim.codedigest import code_digest
from sim.render.live import LiveWorld
from worlds.check import in_world, node_clearance
from worlds.mesh import inside_meshes
from worlds.model import world_parts


def landscape_views(land, config: scenefam.SensorConfig, *, cache: bool = True, progress=None) -> np.ndarray:
    """Sensor views of every panorama of an open landscape file, in file order. With ``cache``
    they are kept beside the file (``FILE.views/KEY.npy``), keyed by what made the panoramas
    (the render job and versions, or the file's size and time for a file without a job), the
    sensor configuration and the preprocessing code, so they are recomputed when any of those
    changes, and only then. A folder that cannot be written just means no cache."""
    return landscape_views_at(land, config, [config.resolution], cache=cache, progress=progress)[config.resolution]


BLOCK = 256  # panoramas or nodes computed at a time, between progress reports
MATCH_BLOCK = 32  # nodes a model's map searches between reports: a slow model's seconds, not minutes


def landscape_views_at(land, config: scenefam.SensorConfig, resolutions, *, cache: bool = True, progress=None) -> dict:
    """``landscape_views`` at each of ``resolutions`` (``config``'s other settings), as a dict
    N -> views: those not cached are computed together, block by block, each panorama imaged
    and equalised once for all of them (``scenefam.views_at_resolutions``), and cached apart.
    ``progress(done, total, what)`` hears of each block."""
    configs = {n: dataclasses.replace(config, resolution=n) for n in resolutions}
    shapes = {n: (len(land), n, n) for n in configs}
    targets = {n: _views_cache_path(land, c) if cache else None for n, c in configs.items()}
    got = {}
    for n in configs:
        found = _load_cached(targets[n], lambda arrays, n=n: arrays["views"].shape == shapes[n])
        if found is not None:
            got[n] = found["views"]
    missing = [n for n in configs if n not in got]
    if missing:
        out = {n: np.empty(shapes[n], np.uint8) for n in missing}
        for start in range(0, len(land), BLOCK):
            block = land.panoramas[start : start + BLOCK]
            views = scenefam.views_at_resolutions(block, config, missing, elevation_deg=land.elevation_deg)
            for n in missing:
                out[n][start : start + len(block)] = views[n]
            if progress is not None:
                progress(start + len(block), len(land), "views")
        for n in missing:
            _store_cached(targets[n], {"views": out[n]}, land.path)
            got[n] = out[n]
    return {n: got[n] for n in resolutions}


def landscape_table(
    land, views, learned, *, config: scenefam.SensorConfig, interval_deg: float, cache: bool = True, progress=None
):
    """The per-node table of an open landscape's ``views`` (from ``landscape_views(land,
    config)``) against a learned model. Perfect memory's is the quiver map, with ``cache`` kept
    beside the views, keyed also by the memory's bytes, the interval and the rotation-search
    code, so a second run on the same route (other starts, thresholds or policies) does not
    search again. Another model's table searches each node when a run first asks for it.
    ``learned`` may also be training views, for the paper's perfect memory. ``progress(done,
    total, what)`` hears of each block of nodes searched."""
    if not isinstance(learned, Learned):
        learned = PerfectMemory().learn(learned, geometry=config.geometry)
    if not isinstance(learned, PerfectLearned) or learned.sequential:
        return learned.table(views, interval_deg=interval_deg)
    memory = learned.memory

    def compute():
        names = ("familiarity", "bearing_deg", "memory_index")
        parts: dict = {name: [] for name in names}
        for start in range(0, len(views), BLOCK):  # node by node, so blocks give the whole table's answer
            match = learned.search(views[start : start + BLOCK], interval_deg=interval_deg)
            for name in names:
                parts[name].append(getattr(match, name))
            if progress is not None:
                progress(min(start + BLOCK, len(views)), len(views), "per-node table")
        return {name: np.concatenate(parts[name]) for name in names}

    target = None
    if cache:
        blob = json.dumps(
            {
                "memory": hashlib.sha256(memory.tobytes()).hexdigest(),
                "shape": memory.shape,
                "interval": float(interval_deg),
                "code": code_digest("scenefam/rotation.py", "scenefam/sad.py", "scenefam/models/*.py"),
            }
        )
        views_path = _views_cache_path(land, config)
        target = views_path.with_name(f"{views_path.stem}-table-{hashlib.sha256(blob.encode()).hexdigest()[:16]}.npz")
    got = _cached(target, compute, lambda got: got["familiarity"].shape == (len(views),), land.path)
    return scenefam.RotationMatch(got["familiarity"], got["bearing_deg"], got["memory_index"])


def _cached(target: Path | None, compute, valid, source) -> dict:
    """Arrays from ``target`` (.npy for one array named ``views``, else .npz) if it exists and
    passes ``valid``, else ``compute()``'s, written there by rename when the folder allows."""
    got = _load_cached(target, valid)
    if got is None:
        got = compute()
        _store_cached(target, got, source)
    return got


def _load_cached(target: Path | None, valid) -> dict | None:
    if target is None or not target.exists():
        return None
    try:
        with open(target, "rb") as file:  # numpy leaves a file open when a damaged .npz fails
            got = {"views": np.load(file)} if target.suffix == ".npy" else dict(np.load(file))
        return got if valid(got) else None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None  # a damaged cache entry is recomputed and replaced


def _store_cached(target: Path | None, arrays: dict, source) -> None:
    if target is None:
        return
    tmp = target.with_name(f"{target.stem}.{os.getpid()}.tmp{target.suffix}")
    try:
        target.parent.mkdir(exist_ok=True)
        if target.suffix == ".npy":
            np.save(tmp, arrays["views"])
        else:
            np.savez(tmp, **arrays)
        os.replace(tmp, target)
    except OSError as exc:
        logging.getLogger(__name__).info("not cached beside %s: %s", source, exc)
        tmp.unlink(missing_ok=True)  # a full disk leaves no half-written entry behind


def _views_cache_path(land, config: scenefam.SensorConfig) -> Path:
    path = Path(land.path)
    made = land.metadata.get("job")
    if made:
        made = [made, land.metadata.get("versions")]
    else:
        stat = path.stat()
        made = [stat.st_size, stat.st_mtime_ns]
    blob = json.dumps(
        {
            "landscape": made,
            "height": land.height,  # a survey at several heights: one level's views
            "sensor": config.to_dict(),
            "code": code_digest("scenefam/sensor.py", "scenefam/lens.py", "scenefam/image.py", "scenefam/filters.py"),
        },
        sort_keys=True,
        default=str,
    )
    return path.with_name(path.name + ".views") / f"{hashlib.sha256(blob.encode()).hexdigest()[:24]}.npy"


@dataclasses.dataclass(frozen=True)
class TrackSetup:
    """What every run on one landscape, route and tracker setting shares (``scenefam track``
    and the GUI build it the same way, so their runs agree). ``table`` is the quiver map
    (``RotationMatch``) for perfect memory, else the model's per-node table."""

    lattice: scenefam.Lattice
    route: Route
    views: np.ndarray
    memory: np.ndarray
    learned: Learned
    table: object
    threshold: float
    interval_deg: float

    @functools.cached_property
    def source(self) -> LandscapeSource:
        return LandscapeSource(self.lattice, self.table, self.route)

    @functools.cached_property
    def match(self) -> scenefam.RotationMatch:
        """Every node's best score and bearing (the quiver map), for maps: the table itself
        for perfect memory, a full search for another model (``full_match`` does it with
        progress, ahead of the first reader)."""
        return self.full_match()

    def full_match(self, progress=None) -> scenefam.RotationMatch:
        """``match``, searched block by block with ``progress(done, total, what)`` after each
        (which may raise to stop it), and kept for every later reader of ``match``."""
        if "match" in self.__dict__:
            return self.__dict__["match"]
        if isinstance(self.table, scenefam.RotationMatch):
            found = self.table
        else:
            parts = []
            for start in range(0, len(self.views), MATCH_BLOCK):
                block = self.views[start : start + MATCH_BLOCK]
                parts.append(self.learned.search(block, interval_deg=self.interval_deg))
                if progress is not None:
                    progress(min(start + MATCH_BLOCK, len(self.views)), len(self.views), "the map of every node")
            fields = ("familiarity", "bearing_deg", "memory_index")
            found = scenefam.RotationMatch(*(np.concatenate([getattr(p, f) for p in parts]) for f in fields))
        self.__dict__["match"] = found  # the cached property's own slot (the dataclass is frozen)
        return found

    @property
    def heading_deg(self) -> float:
        """The start heading: the route's first bearing."""
        return float(self.route.bearings_deg[0])


def track_setup(land, route: Route, tracker: TrackerConfig, *, memory_views=None, progress=None) -> TrackSetup:
    """Views of an open landscape at the tracker's sensor (cached beside it), the training
    memory (from ``memory_views`` when training on another landscape; the learning walk's
    views after the route's), the learned model, its per-node table (cached for perfect
    memory) and the threshold. ``progress(done, total, what)`` hears how the views and the
    table come along."""
    config = tracker.sensor
    if config.rotation_mode != "paper":
        raise ValueError(
            f"rotation_mode={config.rotation_mode!r}: scenefam track and the GUI turn survey views as the paper did "
            "(rotation_mode='paper'); the camera turning is for live runs (scenefam run), and for the lattice "
            "through scenefam.models.base.TurnedTable"
        )
    views = landscape_views(land, config, progress=progress)
    lattice = land.lattice()
    memory = training_memory(
        views if memory_views is None else memory_views,
        route,
        geometry=config.geometry,
        lattice=lattice,
        learning_walk=tracker.learning_walk,
    )
    learned = tracker.model.learn(memory, geometry=config.geometry)
    table = landscape_table(land, views, learned, config=config, interval_deg=tracker.interval_deg, progress=progress)
    setup = TrackSetup(lattice, route, views, memory, learned, table, 0.0, tracker.interval_deg)
    familiarity = setup.match.familiarity if tracker.threshold_reference == "map_mean" else None
    threshold = familiarity_threshold(
        views, learned, divisor=tracker.divisor, reference=tracker.threshold_reference, familiarity=familiarity
    )
    return dataclasses.replace(setup, threshold=threshold)


def run_record(lattice: scenefam.Lattice, start, result) -> dict:
    """One run as ``track.json`` lists it: the start, T, D, steps, the path and every
    considered view, nodes named (transect, point)."""

    def name(node):
        return [int(lattice.transects[node]), int(lattice.points[node])]

    return {
        "start": list(start),
        **result.summary(),
        "path": [name(n) for n in result.positions],
        "headings": [round(h, 3) for h in result.headings],
        "steps_detail": [
            [
                {"view": c.view, "node": name(c.position), "sad": c.familiarity, "bearing": c.bearing_deg}
                for c in s.considered
            ]
            for s in result.steps
        ],
    }


def same_lattice(a: scenefam.Lattice, b: scenefam.Lattice, name_a, name_b) -> None:
    """Refuse two lattices that are not the same node for node, naming both files."""
    if len(a) != len(b):
        reason = f"{len(a)} against {len(b)} nodes"
    elif not (np.array_equal(a.transects, b.transects) and np.array_equal(a.points, b.points)):
        reason = "the same number of nodes, but not the same (transect, point) names in the same order"
    elif not (np.isclose(a.pitch, b.pitch) and np.allclose(a.origin, b.origin)):
        reason = f"pitch {a.pitch:g} m at origin {list(a.origin)} against {b.pitch:g} m at {list(b.origin)}"
    else:
        return
    raise ValueError(
        f"{name_b} and {name_a} are surveys of different lattices ({reason}); training and tracking "
        "views must come from the same nodes"
    )


def landscape_source(
    lattice, views, memory, route: Route, *, interval_deg: float, geometry: str, route_xy=None, model=None
) -> LandscapeSource:
    """A LandscapeSource whose per-node table is ``model``'s (default: perfect memory, whose
    table is the quiver map of ``views`` against ``memory``) learned from ``memory``
    (``route_xy``: the route's own positions when it is a free path, not lattice nodes)."""
    learned = (model or PerfectMemory()).learn(memory, geometry=geometry)
    table = learned.table(views, interval_deg=interval_deg)
    return LandscapeSource(lattice, getattr(table, "match", table), route, route_xy=route_xy)


def standing_room(world):
    """A test ``free((x, y))``: whether the camera, at the world's camera height, can stand
    there (inside the world and clear of its geometry)."""
    z, clearance = world.camera_height, node_clearance(world)
    parts = [p for p in world_parts(world) if p.center[2] - max(p.size) <= z <= p.center[2] + max(p.size)]
    solid = bool(world.meshes)

    def free(position) -> bool:
        return (
            in_world(world, *position)
            and not any(p.contains((*position, z), clearance) for p in parts)
            and not (solid and inside_meshes(world, [(*position, z)])[0])
        )

    return free


class LiveSource:
    """Considered views rendered on demand: each candidate place is rendered facing north and
    searched over rotations by the learned model (``learned``: a ``Learned``, or training
    views for the paper's perfect memory). Steps are ``step_m`` long towards the
    considered bearing, or, with ``lattice``, one lattice step in its octant (so positions stay
    on that lattice's nodes). A step into geometry or out of the world leads nowhere."""

    def __init__(
        self,
        live: LiveWorld,
        learned,
        route_xy,
        *,
        config: scenefam.SensorConfig,
        interval_deg: float,
        step_m: float = 0.127,
        lattice: scenefam.Lattice | None = None,
    ):
        if not step_m > 0:
            raise ValueError(f"step_m={step_m!r} must be a positive length in metres")
        if not isinstance(learned, Learned):  # training views: the paper's perfect memory
            learned = PerfectMemory().learn(learned, geometry=config.geometry)
        self.live, self.learned, self.config = live, learned, config
        self.interval, self.step_m, self.lattice = interval_deg, step_m, lattice
        self.route_xy = np.asarray(route_xy, float)
        self.pitch = lattice.pitch if lattice is not None else 0.127
        self.free = standing_room(live.world)
        self._angles = angles_for_interval(interval_deg)
        self._views: dict = {}
        self._found: dict = {}

    def step(self, position, bearing_deg: float):
        x, y = position
        if self.lattice is not None:
            dt, dp = octant_step(bearing_deg)
            target = (round(x + dp * self.pitch, 9), round(y + dt * self.pitch, 9))
        else:
            b = np.radians(bearing_deg)
            target = (x + self.step_m * np.sin(b), y + self.step_m * np.cos(b))
        return target if self.free(target) else None

    def evaluate(self, position, context):
        key = self.key(position)
        if not self.learned.sequential:  # the answer cannot change: a revisited place is looked up
            if key not in self._found:
                self._found[key] = self._answer(self._look(position), None)[:2]
            return (*self._found[key], context)
        if key not in self._views:  # the answer depends on the context: the views are kept, not rendered again
            self._views[key] = self._look(position)
        return self._answer(self._views[key], context)

    def _look(self, position):
        """The view at a place facing north; turning the camera (``rotation_mode="sensor"``),
        the views it makes there turned right by each angle of the search."""
        if self.config.rotation_mode == "paper":
            return self.live.view(position[0], position[1], 0.0, self.config)
        panorama = self.live.panorama(position[0], position[1], 0.0)
        return scenefam.turned_views(panorama, self.config, self._angles, elevation_deg=self.live.camera.elevation_deg)

    def _answer(self, look, context):
        if self.config.rotation_mode == "paper":
            return self.learned.evaluate(look, interval_deg=self.interval, context=context)
        return self.learned.evaluate_turned(look, self._angles, context=context)

    def _offsets(self, position):
        return self.route_xy - np.asarray(position, float)

    def route_distance(self, position) -> float:
        d = self._offsets(position)
        return float(np.hypot(d[:, 0], d[:, 1]).min())

    def route_progress(self, position) -> int:
        d = self._offsets(position)
        return int(np.hypot(d[:, 0], d[:, 1]).argmin())

    def at_goal(self, position) -> bool:
        end = self.route_xy[-1]
        return bool(max(abs(position[0] - end[0]), abs(position[1] - end[1])) <= 2 * self.pitch + 1e-6)

    def goal_distance(self, position) -> float:
        end = self.route_xy[-1]
        return float(np.hypot(position[0] - end[0], position[1] - end[1]))

    def key(self, position):
        return (round(position[0] * 1000), round(position[1] * 1000))
