"""Training routes on a survey lattice: a route from waypoints or from a free path's frames, a
learning walk around its start, the memory learned along it, and the familiarity threshold."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.lattice import Lattice
from scenefam.models import Learned, PerfectMemory
from scenefam.rotation import rotations

#: The SAD to beat, before the divisor: the mean SAD of the surveyed views against the
#: training views (the paper's), or the mean of the familiarity map (each view's best match).
THRESHOLD_REFERENCES = ("mean_sad", "map_mean")


@dataclasses.dataclass(frozen=True)
class Route:
    """A training route on a lattice: node indices in order and each node's bearing (the
    compass bearing of its segment). A waypoint shared by two segments appears once per
    segment, with each segment's bearing."""

    nodes: np.ndarray
    bearings_deg: np.ndarray
    waypoints: tuple[tuple[int, int], ...]

    def __len__(self) -> int:
        return int(self.nodes.shape[0])


def route_from_waypoints(lattice: Lattice, waypoints: Sequence[Sequence[int]]) -> Route:
    """The nodes intersected by the segments between consecutive (transect, point) waypoints,
    each with its segment's bearing read as a compass reads it: in whole degrees (the nearest,
    halves up). Every waypoint and every intersected node must exist. A waypoint shared by two
    segments is kept once per segment, with each segment's bearing: the cart stands there
    facing one way and then the other."""
    pts: list[tuple[int, int]] = []
    for w in waypoints:
        pair = tuple(int(v) for v in w)
        if len(pair) != 2:
            raise ValueError(f"waypoints: {tuple(w)!r} must be a (transect, point) pair")
        pts.append((pair[0], pair[1]))
    if len(pts) < 2:
        raise ValueError(f"waypoints must hold at least two (transect, point) nodes; got {len(pts)}")
    for t, p in pts:
        lattice.index(t, p)  # raises naming the node if it is off the lattice
    table, t0, p0 = lattice.grid()
    nodes, bearings, off = [], [], []
    for (ta, pa), (tb, pb) in zip(pts, pts[1:]):
        if (ta, pa) == (tb, pb):
            raise ValueError(f"waypoint (transect {ta}, point {pa}) repeats; a segment needs two distinct nodes")
        bearing = float(np.floor(np.degrees(np.arctan2(pb - pa, tb - ta)) % 360.0 + 0.5) % 360.0)
        steps = 8 * max(abs(tb - ta), abs(pb - pa))
        seg: list[int] = []
        missing: list[tuple[int, int]] = []
        for s in np.linspace(0.0, 1.0, steps + 1):
            t, p = int(np.floor(ta + s * (tb - ta) + 0.5)), int(np.floor(pa + s * (pb - pa) + 0.5))
            k = table[t - t0, p - p0] if 0 <= t - t0 < table.shape[0] and 0 <= p - p0 < table.shape[1] else -1
            if k < 0:
                if (t, p) not in missing:
                    missing.append((t, p))
            elif not seg or seg[-1] != k:
                seg.append(int(k))
        if missing:
            shown = ", ".join(f"(transect {t}, point {p})" for t, p in missing[:3])
            more = f" and {len(missing) - 3} more" if len(missing) > 3 else ""
            off.append(
                f"the segment from (transect {ta}, point {pa}) to (transect {tb}, point {pb}) crosses "
                f"{shown}{more}, not on the lattice"
            )
        nodes.extend(seg)
        bearings.extend([bearing] * len(seg))
    if off:
        raise ValueError("; ".join(off) + " (add a waypoint to go round)")
    return Route(np.asarray(nodes, np.int64), np.asarray(bearings), tuple(pts))


def route_from_frames(lattice: Lattice, frames_xy: ArrayLike, headings_deg: ArrayLike) -> Route:
    """A route from a free trajectory: each frame's nearest lattice node with the frame's own
    heading (the frames' views, already facing their headings, are the memory)."""
    xy = np.asarray(frames_xy, dtype=np.float64).reshape(-1, 2)
    headings = np.asarray(headings_deg, dtype=np.float64).reshape(-1)
    if len(xy) < 2 or len(headings) != len(xy):
        raise ValueError(
            f"need at least two frames with one heading each; got {len(xy)} positions, {len(headings)} headings"
        )
    grid = lattice.xy
    nearest = np.argmin(np.hypot(grid[:, None, 0] - xy[None, :, 0], grid[:, None, 1] - xy[None, :, 1]), axis=0)
    return Route(nearest.astype(np.int64), headings % 360.0, ())


@dataclasses.dataclass(frozen=True)
class LearningWalk:
    """Training beyond the route (the paper's Discussion): ``views`` places on a loop of
    ``radius_m`` round the route's end, each view facing the goal, as an ant's learning walk
    looks back at its nest; added to the memory after the route's views."""

    radius_m: float = 0.5
    views: int = 16

    def __post_init__(self) -> None:
        if not (isinstance(self.radius_m, (int, float)) and 0 < self.radius_m <= 10):
            raise ValueError(f"learning walk radius_m={self.radius_m!r} must be a length in (0, 10] metres")
        _checks.integer("learning walk views", self.views, minimum=1, maximum=360)

    def places(self, goal_xy: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The walk's places (k, 2) metres, at compass bearings 0, 360/k, ... from the goal, and
        each one's heading (k,): whole compass degrees towards the goal."""
        gx, gy = np.asarray(goal_xy, dtype=np.float64).reshape(2)
        around = np.arange(self.views) * 360.0 / self.views
        rad = np.radians(around)
        xy = np.column_stack([gx + self.radius_m * np.sin(rad), gy + self.radius_m * np.cos(rad)])
        return xy, np.floor((around + 180.0) % 360.0 + 0.5) % 360.0


def learning_walk_route(lattice: Lattice, route: Route, walk: LearningWalk) -> Route:
    """The walk on a lattice: each place's nearest node (places with no node within a lattice
    pitch are dropped, as are repeats), facing the route's end, in whole compass degrees."""
    goal = lattice.xy[route.nodes[-1]]
    places, _ = walk.places(goal)
    grid = lattice.xy
    nodes: list[int] = []
    for x, y in places:
        d = np.hypot(grid[:, 0] - x, grid[:, 1] - y)
        k = int(d.argmin())
        if d[k] <= lattice.pitch and k not in nodes and k != route.nodes[-1]:
            nodes.append(k)
    towards = [np.degrees(np.arctan2(goal[0] - grid[k, 0], goal[1] - grid[k, 1])) % 360.0 for k in nodes]
    bearings = np.floor(np.asarray(towards, float) + 0.5) % 360.0
    return Route(np.asarray(nodes, np.int64), bearings, ())


def training_memory(
    views: ArrayLike, route: Route, *, geometry: str, lattice: Lattice, learning_walk: LearningWalk | None = None
) -> np.ndarray:
    """The route's memory (``route_memory``), followed by the learning walk's views if one is
    given; a walk with no place on the lattice is refused (it would add nothing)."""
    memory = route_memory(views, route, geometry=geometry)
    if learning_walk is None:
        return memory
    walk = learning_walk_route(lattice, route, learning_walk)
    if not len(walk):
        raise ValueError(
            f"learning walk radius_m={learning_walk.radius_m:g}: none of its {learning_walk.views} places lies "
            "within a lattice pitch of a surveyed node other than the route's end; give a radius the survey covers"
        )
    return np.concatenate([memory, route_memory(views, walk, geometry=geometry)])


def route_memory(views: ArrayLike, route: Route, *, geometry: str) -> np.ndarray:
    """The training views: each route node's view (stored facing north) turned to its bearing."""
    stack = _checks.views("views", views)
    out = np.empty((len(route), *stack.shape[1:]), np.uint8)
    for bearing in np.unique(route.bearings_deg):
        sel = np.flatnonzero(route.bearings_deg == bearing)
        out[sel] = rotations(stack[route.nodes[sel]], [bearing], geometry=geometry)[:, 0]
    return out


def familiarity_threshold(
    views: ArrayLike,
    memory: ArrayLike | Learned,
    *,
    divisor: float,
    reference: str = "mean_sad",
    familiarity: ArrayLike | None = None,
) -> float:
    """The score a view must beat. With ``reference`` ``mean_sad`` (the paper's), the mean
    score of the surveyed ``views`` against the memory, divided by ``divisor`` (>= 2; higher is
    stricter), measured up from the model's floor (the mean score of its own training views):
    ``floor + (mean - floor) / divisor``. For perfect memory the floor is 0 (a training view
    matches itself), so this is the paper's mean SAD over the divisor, exactly; for a model
    whose training views do not score 0 (InfoMax) a bare ``mean / divisor`` could lie below
    anything it can score, and the floor keeps the divisor's meaning: the share of the way
    from "unfamiliar on average" down to "as familiar as a training view". With ``map_mean``,
    the mean of ``familiarity`` (the familiarity map: each surveyed view's best score over
    turns), from the same floor. ``memory`` is a learned model, or training views for the
    paper's perfect memory."""
    check_divisor("divisor", divisor)
    _checks.choice("reference", reference, THRESHOLD_REFERENCES)
    learned = memory if isinstance(memory, Learned) else PerfectMemory().learn(memory, geometry="polar")
    if reference == "map_mean":
        if familiarity is None:
            raise ValueError("reference='map_mean' needs familiarity= (the familiarity map's values)")
        mean = float(np.asarray(familiarity, dtype=np.float64).mean())
    else:
        mean = learned.mean_score(views)
    floor = learned.floor
    return float(mean / divisor) if floor == 0 else float(floor + (mean - floor) / divisor)


def check_divisor(name: str, divisor: object) -> float:
    """The threshold divisor: a finite number of at least 2 (the paper's rule)."""
    if isinstance(divisor, bool) or not isinstance(divisor, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number; got {divisor!r}")
    if not 2 <= divisor < np.inf:
        raise ValueError(f"{name}={divisor!r} must be at least 2 and finite (the paper's threshold)")
    return float(divisor)
