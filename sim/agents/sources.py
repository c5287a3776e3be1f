"""The live view source: considered views rendered on demand in a world at continuous poses,
and where the camera can stand there (the landscape source is the core's, over a ``TrackSetup``)."""

from __future__ import annotations

import numpy as np

import scenefam
from scenefam.models import Learned
from scenefam.rotation import angles_for_interval
from scenefam.tracking import octant_step
from sim.agents.caches import PAPERS_MODEL
from sim.render.live import LiveWorld
from worlds.check import in_world, node_clearance
from worlds.mesh import inside_meshes
from worlds.model import world_parts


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


def scan_angles(heading_deg: float, scan_deg: float, interval_deg: float) -> np.ndarray:
    """The compass bearings a scan looks along, in its order, as BoB's Ardin et al. (2016) port
    scans (``state_handler.cc``): from ``scan_deg / 2`` left of the heading, rightwards in steps of
    ``interval_deg``, ``scan_deg / interval_deg`` of them (120 in 2: -60 .. +58)."""
    turns = scan_deg / interval_deg
    if abs(turns - round(turns)) > 1e-9:
        raise ValueError(f"a scan of {scan_deg:g} degrees is not a whole number of {interval_deg:g}-degree turns")
    return np.mod(heading_deg - scan_deg / 2 + interval_deg * np.arange(round(turns)), 360.0)


class LiveSource:
    """Considered views rendered on demand: each candidate place is rendered facing north and
    searched over rotations by the learned model (``learned``: a ``Learned``, or training
    views for the paper's perfect memory). Steps are ``step_m`` long towards the
    considered bearing, or, with ``lattice``, one lattice step in its octant (so positions stay
    on that lattice's nodes). A step into geometry or out of the world leads nowhere. ``goal_m``
    is the goal's radius about the route's end (None: the paper's two pitches)."""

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
        route_headings=None,
        goal_m: float | None = None,
    ):
        if not step_m > 0:
            raise ValueError(f"step_m={step_m!r} must be a positive length in metres")
        if not isinstance(learned, Learned):  # training views: the paper's perfect memory
            learned = PAPERS_MODEL.learn(learned, geometry=config.geometry)
        self.live, self.learned, self.config = live, learned, config
        self.interval, self.step_m, self.lattice = interval_deg, step_m, lattice
        self.route_xy = np.asarray(route_xy, float)
        # where a reset faces: the route's own headings, else its direction of travel at each place
        travel = np.diff(self.route_xy, axis=0)
        travel = np.vstack([travel, travel[-1:]]) if len(travel) else np.zeros((1, 2))
        default = np.degrees(np.arctan2(travel[:, 0], travel[:, 1])) % 360.0
        self.route_headings = default if route_headings is None else np.asarray(route_headings, float)
        self.pitch = lattice.pitch if lattice is not None else 0.127
        self.free = standing_room(live.world)
        self._angles = angles_for_interval(interval_deg)
        self._views: dict = {}
        self._found: dict = {}
        self._scanned_at, self._scanned = None, None  # the last place scanned and its panorama
        if goal_m is not None and not (isinstance(goal_m, (int, float)) and 0 < goal_m < np.inf):
            raise ValueError(f"goal_m={goal_m!r} must be a positive distance in metres, or None")
        self.goal_m = goal_m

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

    def evaluate_scan(self, position, context, heading_deg: float, scan_deg: float):
        """``evaluate`` over a scan of ``scan_deg`` about ``heading_deg``, as BoB's Ardin et al.
        (2016) port scans (``projects/ardin_mb/state_handler.cc``): from ``scan_deg / 2`` left of
        the heading, rightwards in steps of the search interval, ``scan_deg / interval`` turns (so
        120 in 2 is -60 .. +58), and the first lowest score in that order wins a tie. The camera
        must turn to see them."""
        if self.config.rotation_mode != "sensor":
            raise ValueError(
                f"a scan of {scan_deg:g} degrees turns the camera: it needs rotation_mode='sensor', "
                f"not {self.config.rotation_mode!r}"
            )
        angles = scan_angles(heading_deg, scan_deg, self.interval)
        key = self.key(position)
        if self._scanned_at != key:
            self._scanned_at, self._scanned = key, self.live.panorama(position[0], position[1], 0.0)
        turned = scenefam.turned_views(self._scanned, self.config, angles, elevation_deg=self.live.camera.elevation_deg)
        return self.learned.evaluate_turned(turned, angles, context=context, ties="first")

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
        """Within two lattice pitches of the route's end along each axis (the paper's goal), or,
        with ``goal_m``, nearer the end than that (BoB's ``RouteArdin::atDestination``)."""
        end = self.route_xy[-1]
        if self.goal_m is not None:
            return bool(np.hypot(position[0] - end[0], position[1] - end[1]) < self.goal_m)
        return bool(max(abs(position[0] - end[0]), abs(position[1] - end[1])) <= 2 * self.pitch + 1e-6)

    def goal_distance(self, position) -> float:
        end = self.route_xy[-1]
        return float(np.hypot(position[0] - end[0], position[1] - end[1]))

    def key(self, position):
        return (round(position[0] * 1000), round(position[1] * 1000))

    def route_place(self, index: int):
        k = min(max(int(index), 0), len(self.route_xy) - 1)
        return (float(self.route_xy[k, 0]), float(self.route_xy[k, 1])), float(self.route_headings[k]), k
