"""The scene-familiarity tracking agent (the paper's Methods, "Scene familiarity tracking
algorithm") and its metrics; its training routes and threshold are ``scenefam.routes``.

The agent is written once against a view source: given where it stands and a compass bearing,
a source says where one step that way leads (or that it leads nowhere), how familiar the view
there is and which bearing it suggests, and how far a place is from the route. A landscape
source answers from a per-node table; ``sim.agents.sources`` renders live.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Generator, Hashable
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.lattice import Lattice
from scenefam.models import MatchTable, NodeTable
from scenefam.rotation import RotationMatch
from scenefam.routes import (  # noqa: F401  (the routes and threshold, importable from here as before)
    THRESHOLD_REFERENCES,
    LearningWalk,
    Route,
    check_divisor,
    familiarity_threshold,
    learning_walk_route,
    route_from_frames,
    route_from_waypoints,
    route_memory,
    training_memory,
)

#: Considered views, in order: front, 45 right, 45 left, 90 right, 90 left.
OFFSETS = (0.0, 45.0, -45.0, 90.0, -90.0)
# Lattice steps by compass octant (0 = north, clockwise) as (d transect, d point).
_OCTANTS = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))


def octant_step(bearing_deg: float) -> tuple[int, int]:
    """The lattice step (d transect, d point) nearest a compass bearing: one of 8 neighbours."""
    return _OCTANTS[int(np.floor(((bearing_deg % 360.0) + 22.5) / 45.0)) % 8]


#: How the agent moves. ``paper``: Gaffin & Brayfield's, judging up to five views one step
#: ahead and taking the first familiar one. ``scan``: the field's usual route follower (e.g.
#: Baddeley et al. 2012; Zeil et al. 2003's rotational image difference): at its own place, the
#: best-matching heading over every turn, then one step along it; the threshold is only recorded.
NAVIGATORS = ("paper", "scan")
# How a failed run ended: every failure but ``boxed_in`` spent the whole step budget
# (``TrackResult.budget_used``), and the mode says what it was doing meanwhile.
FAILURE_MODES = ("oscillation", "loop_back", "wandering", "boxed_in")
#: After a step the agent faces the bearing its chosen view suggested (the paper's agent), or
#: the direction it stepped.
HEADING_POLICIES = ("best_bearing", "step_direction")
#: When none of the considered views leads anywhere (an edge of the lattice, with views 1-3):
#: stop there, turn round and go on, or consider views 4 and 5 as well for that step.
EDGE_POLICIES = ("stop", "turn_back", "wider_views")


class ViewSource(Protocol):
    """What the agent asks of the world. Positions are opaque to the agent."""

    def step(self, position: int, bearing_deg: float) -> int | None:
        """Where one step towards ``bearing_deg`` leads, or None if nowhere."""

    def evaluate(self, position: int, context: Any) -> tuple[float, float, Any]:
        """(best score over turns, the compass bearing it suggests, the model's context after
        choosing this view); ``context`` is None at the start, and what the chosen view
        returned after each step (a sequence model's place in the route)."""

    def route_distance(self, position: int) -> float:
        """Metres to the nearest route node."""

    def route_progress(self, position: int) -> int:
        """Index along the route of the nearest route node."""

    def at_goal(self, position: int) -> bool:
        """Whether the position is within 2 lattice points of the route's end."""

    def goal_distance(self, position: int) -> float:
        """Metres to the route's end."""

    def key(self, position: int) -> Hashable:
        """A hashable identity of a position (to detect revisits)."""

    def route_place(self, index: int) -> tuple[Any, float, int]:
        """The route's ``index``-th place (clamped to the route), the heading there and the
        clamped index: where a reset puts the agent."""

    def evaluate_scan(
        self, position: int, context: Any, heading_deg: float, scan_deg: float
    ) -> tuple[float, float, Any]:
        """``evaluate`` over the turns within ``scan_deg / 2`` of ``heading_deg`` only (a scanning
        agent that turns less than the whole circle)."""


@dataclasses.dataclass
class Consideration:
    view: int  # 1-based, the paper's numbering
    position: object
    familiarity: float
    bearing_deg: float
    context: Any = None


@dataclasses.dataclass
class TrackStep:
    position: object
    heading_deg: float
    considered: list[Consideration]
    chosen: int  # index into considered
    passed: bool  # whether the chosen view beat the threshold


#: A run's columns in a results table, in the order ``TrackResult.row`` gives their values.
RUN_COLUMNS = ("success", "T", "D_m", "steps", "end_distance_m", "failure_mode")


@dataclasses.dataclass
class TrackResult:
    success: bool
    T: int  # views considered (the paper's time proxy)
    D: float  # metres: sum over selected views of the distance to the nearest route node
    end_distance: float  # metres from where the run ended to the route's end (0-ish on success)
    positions: list
    headings: list[float]
    steps: list[TrackStep]
    failure_mode: str | None
    budget_used: bool = False  # the run spent every step it was allowed
    oscillation_at: Any = None  # where an oscillating run shuttled (the most visited recent place)
    reset_from: list = dataclasses.field(default_factory=list)  # (step, place) of every reset

    @property
    def resets(self) -> int:
        """How often the agent strayed beyond the reset distance and was put back on the route."""
        return len(self.reset_from)

    def row(self, *, digits: int = 3) -> tuple:
        """The run's values under ``RUN_COLUMNS``, as a results table holds them.

        Parameters
        ----------
        digits : int, default 3
            Decimal places of D and the end distance (metres).

        Returns
        -------
        tuple
            Success as 0 or 1, T, D, steps, the end distance, and the failure mode ("" for none).
        """
        return (
            int(self.success),
            self.T,
            round(self.D, digits),
            len(self.steps),
            round(self.end_distance, digits),
            self.failure_mode or "",
        )

    def summary(self) -> dict:
        at = self.oscillation_at
        return {
            "success": self.success,
            "T": self.T,
            "D": round(self.D, 6),
            "steps": len(self.steps),
            "end_distance_m": round(self.end_distance, 6),
            "failure_mode": self.failure_mode,
            "budget_used": self.budget_used,
            "oscillation_at": None if at is None else [round(float(v), 4) for v in np.atleast_1d(at)],
            "resets": self.resets,
        }

    def failure_text(self) -> str:
        """How the run ended, in words: "reached the end", or what it did and where."""
        if self.success:
            return "reached the end"
        if self.failure_mode == "boxed_in":
            return f"boxed in after {len(self.steps)} steps: no considered view led anywhere"
        where = ""
        if self.oscillation_at is not None:
            where = " at (" + ", ".join(f"{float(v):g}" for v in np.atleast_1d(self.oscillation_at)) + ")"
        doing = {"oscillation": f"oscillating{where}", "loop_back": "running back down the route"}
        return f"used its whole budget of {len(self.steps)} steps, {doing.get(self.failure_mode or '', 'wandering')}"


def track(
    source: ViewSource,
    *,
    start: int,
    heading_deg: float,
    threshold: float,
    views: int = 5,
    max_steps: int = 500,
    heading_policy: str = "best_bearing",
    edge_policy: str = "stop",
    navigator: str = "paper",
    reset_m: float | None = None,
    scan_deg: float = 360.0,
) -> TrackResult:
    """Run the agent from ``start`` facing ``heading_deg`` until it is within 2 lattice points
    of the route's end, or ``max_steps`` steps are spent. ``heading_policy`` and ``edge_policy``
    settle two choices the paper leaves open (``HEADING_POLICIES``, ``EDGE_POLICIES``);
    ``navigator`` is how it moves (``NAVIGATORS``: the paper's agent, or scanning). With
    ``reset_m`` a step that ends farther than that from every route place is undone the field's
    way (``Resets``) and counted; the paper's agent has none. ``scan_deg``: how much of the
    circle the scanning navigator turns through, centred on its heading (the field's 120, or
    all 360)."""
    walk = iter_track(
        source,
        start=start,
        heading_deg=heading_deg,
        threshold=threshold,
        views=views,
        max_steps=max_steps,
        heading_policy=heading_policy,
        edge_policy=edge_policy,
        navigator=navigator,
        reset_m=reset_m,
        scan_deg=scan_deg,
    )
    while True:
        try:
            next(walk)
        except StopIteration as done:
            return done.value


def iter_track(
    source: ViewSource,
    *,
    start: int,
    heading_deg: float,
    threshold: float,
    views: int = 5,
    max_steps: int = 500,
    heading_policy: str = "best_bearing",
    edge_policy: str = "stop",
    navigator: str = "paper",
    reset_m: float | None = None,
    scan_deg: float = 360.0,
) -> Generator[TrackStep, None, TrackResult]:
    """``track`` one step at a time: a generator that yields each ``TrackStep`` as it is taken
    and returns the ``TrackResult`` (``StopIteration.value``), for displays that follow a run."""
    views = _checks.integer("views", views, minimum=1, maximum=len(OFFSETS))
    max_steps = _checks.integer("max_steps", max_steps, minimum=1)
    _checks.choice("heading_policy", heading_policy, HEADING_POLICIES)
    _checks.choice("edge_policy", edge_policy, EDGE_POLICIES)
    _checks.choice("navigator", navigator, NAVIGATORS)
    resets = Resets(source, check_reset_m("reset_m", reset_m)) if reset_m is not None else None
    scan_deg = check_scan_deg("scan_deg", scan_deg)
    if scan_deg < 360.0 and navigator != "scan":
        raise ValueError(
            f"scan_deg={scan_deg:g} applies to the scanning navigator (navigator='scan'), not {navigator!r}"
        )
    if navigator == "scan":
        return _scan(source, start, float(heading_deg) % 360.0, threshold, max_steps, resets, scan_deg)
    return _walk(
        source, start, float(heading_deg) % 360.0, threshold, views, max_steps, heading_policy, edge_policy, resets
    )


def check_scan_deg(name: str, value: object) -> float:
    """A scan's width: degrees in (0, 360]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value <= 360:
        raise ValueError(f"{name}={value!r} must be a scan width in degrees, more than 0 and at most 360")
    return float(value)


def check_reset_m(name: str, value: object) -> float:
    """A reset distance: a positive finite number of metres."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < np.inf:
        raise ValueError(f"{name}={value!r} must be a positive finite distance in metres")
    return float(value)


class Resets:
    """The field's reset rule, as BoB robotics' Ardin et al. (2016) port applies it after every
    step (``projects/ardin_mb/state_handler.cc``, ``checkAntPosition``): farther than ``beyond_m``
    from the nearest route place, the agent is put on the route place after the farther of that
    nearest place and the farthest place it has reached, facing as the route does there, and an
    error is counted; within it, the farthest place reached advances to the nearest one."""

    def __init__(self, source: ViewSource, beyond_m: float):
        self.source, self.beyond_m = source, beyond_m
        self.furthest = 0
        self.reset_from: list = []

    def after(self, step: int, position: Any, heading: float) -> tuple[Any, float]:
        """Where the agent stands and faces after step ``step`` ended at ``position``."""
        nearest = self.source.route_progress(position)
        if self.source.route_distance(position) <= self.beyond_m:
            self.furthest = max(self.furthest, nearest)
            return position, heading
        place, snapped_heading, snapped = self.source.route_place(max(nearest, self.furthest) + 1)
        self.furthest = max(self.furthest, snapped)
        self.reset_from.append((step, position))
        return place, float(snapped_heading) % 360.0


def _scan(
    source: ViewSource,
    start: int,
    heading: float,
    threshold: float,
    max_steps: int,
    resets: Resets | None,
    scan_deg: float = 360.0,
) -> Generator[TrackStep, None, TrackResult]:
    """The scanning agent: each step judges the view at its own place over every turn (one
    considered view, numbered 1) and steps along the bearing it suggests."""
    position: Any = start
    positions, headings = [position], [heading]
    steps: list[TrackStep] = []
    T, D = 0, 0.0
    context: Any = None
    success = source.at_goal(position)
    boxed_in = False
    while not success and len(steps) < max_steps:
        if scan_deg < 360.0:
            familiarity, bearing, after = source.evaluate_scan(position, context, heading, scan_deg)
        else:
            familiarity, bearing, after = source.evaluate(position, context)
        T += 1
        target = source.step(position, bearing)
        if target is None:
            boxed_in = True
            break
        here = Consideration(1, position, float(familiarity), float(bearing), after)
        steps.append(TrackStep(position, heading, [here], 0, bool(familiarity < threshold)))
        yield steps[-1]
        position, context, heading = target, after, float(bearing) % 360.0
        D += source.route_distance(position)
        success = source.at_goal(position)
        if resets is not None and not success:
            position, heading = resets.after(len(steps) - 1, position, heading)
            success = source.at_goal(position)
        positions.append(position)
        headings.append(heading)
    return _result(source, success, boxed_in, T, D, positions, headings, steps, max_steps, resets)


def _walk(
    source: ViewSource,
    start: int,
    heading: float,
    threshold: float,
    views: int,
    max_steps: int,
    heading_policy: str,
    edge_policy: str,
    resets: Resets | None,
) -> Generator[TrackStep, None, TrackResult]:
    position: Any = start  # opaque to the agent: a node, or a pose in a live world
    positions, headings = [position], [heading]
    steps: list[TrackStep] = []
    T, D = 0, 0.0
    context: Any = None
    success = source.at_goal(position)
    boxed_in, turned = False, False
    while not success and len(steps) < max_steps:
        considered, chosen, passed = [], None, False
        n_views = len(OFFSETS) if edge_policy == "wider_views" and turned else views
        for k, offset in enumerate(OFFSETS[:n_views]):
            target = source.step(position, heading + offset)
            if target is None:
                continue
            familiarity, bearing, after = source.evaluate(target, context)
            T += 1
            considered.append(Consideration(k + 1, target, float(familiarity), float(bearing), after))
            if familiarity < threshold:
                chosen, passed = len(considered) - 1, True
                break
        if not considered:
            # No considered view leads anywhere (an edge, with views 1-3 only).
            if edge_policy == "turn_back" and not turned:
                turned, heading = True, (heading + 180.0) % 360.0
                continue
            if edge_policy == "wider_views" and not turned and views < len(OFFSETS):
                turned = True
                continue
            boxed_in = True
            break
        turned = False
        if chosen is None:
            chosen = min(range(len(considered)), key=lambda i: considered[i].familiarity)
        pick = considered[chosen]
        steps.append(TrackStep(position, heading, considered, chosen, passed))
        yield steps[-1]
        position, context = pick.position, pick.context
        heading = (pick.bearing_deg if heading_policy == "best_bearing" else heading + OFFSETS[pick.view - 1]) % 360.0
        D += source.route_distance(position)
        success = source.at_goal(position)
        if resets is not None and not success:
            position, heading = resets.after(len(steps) - 1, position, heading)
            success = source.at_goal(position)
        positions.append(position)
        headings.append(heading)
    return _result(source, success, boxed_in, T, D, positions, headings, steps, max_steps, resets)


def _result(
    source: ViewSource,
    success: bool,
    boxed_in: bool,
    T: int,
    D: float,
    positions: list,
    headings: list[float],
    steps: list[TrackStep],
    max_steps: int,
    resets: Resets | None = None,
) -> TrackResult:
    """The run's result and, for a failure, how it ended."""
    failure, at = (None, None) if success else ("boxed_in", None) if boxed_in else _failure_mode(source, positions)
    return TrackResult(
        success,
        T,
        D,
        source.goal_distance(positions[-1]),
        positions,
        headings,
        steps,
        failure,
        budget_used=not success and len(steps) >= max_steps,
        oscillation_at=at,
        reset_from=[] if resets is None else resets.reset_from,
    )


def _failure_mode(source: ViewSource, positions: list) -> tuple[str, Any]:
    """What a run that spent its budget was doing at the end, and where it oscillated."""
    recent = positions[-12:]
    keys = [source.key(p) for p in recent]
    if len(set(keys)) <= 3:
        return "oscillation", recent[max(range(len(keys)), key=keys.count)]
    progress = [source.route_progress(p) for p in positions]
    near = [source.route_distance(p) for p in positions]
    best = int(np.argmax(progress))
    # Having come along the route, it turned and ran back down it towards the start.
    if best < len(progress) - 1 and progress[best] - progress[-1] >= 5 and np.median(near[best:]) <= 0.3:
        return "loop_back", None
    return "wandering", None


class LandscapeSource:
    """Views at lattice nodes, answered from a per-node table (the quiver map, or a model's
    ``NodeTable``): a node's best match depends only on the node, the memory and the sensor
    (and a sequence model's context), never on the agent's heading, so one table serves every
    start point and threshold of a sweep."""

    def __init__(
        self,
        lattice: Lattice,
        table: RotationMatch | NodeTable,
        route: Route,
        *,
        route_xy: ArrayLike | None = None,
    ):
        """``route_xy`` (metres) replaces the route nodes' positions for distances and the goal:
        a free trajectory's own frame positions."""
        self.lattice, self.route, self.table = lattice, route, table
        self._lookup = (MatchTable(table) if isinstance(table, RotationMatch) else table).lookup
        self._grid, self._t0, self._p0 = lattice.grid()
        xy = lattice.xy
        route_xy = xy[route.nodes] if route_xy is None else np.asarray(route_xy, float)
        d = np.hypot(xy[:, None, 0] - route_xy[None, :, 0], xy[:, None, 1] - route_xy[None, :, 1])
        self._route_distance = d.min(axis=1)
        self._route_progress = d.argmin(axis=1)
        end = route_xy[-1]
        reach = 2 * lattice.pitch + 1e-6  # within 2 lattice points (Chebyshev) of the end
        self._goal = (np.abs(xy[:, 0] - end[0]) <= reach) & (np.abs(xy[:, 1] - end[1]) <= reach)
        self._goal_distance = np.hypot(xy[:, 0] - end[0], xy[:, 1] - end[1])

    def step(self, node: int, bearing_deg: float) -> int | None:
        dt, dp = octant_step(bearing_deg)
        t = self.lattice.transects[node] + dt - self._t0
        p = self.lattice.points[node] + dp - self._p0
        if 0 <= t < self._grid.shape[0] and 0 <= p < self._grid.shape[1] and self._grid[t, p] >= 0:
            return int(self._grid[t, p])
        return None

    def evaluate(self, node: int, context: Any) -> tuple[float, float, Any]:
        return self._lookup(node, context)

    def route_distance(self, node: int) -> float:
        return float(self._route_distance[node])

    def route_progress(self, node: int) -> int:
        return int(self._route_progress[node])

    def at_goal(self, node: int) -> bool:
        return bool(self._goal[node])

    def goal_distance(self, node: int) -> float:
        return float(self._goal_distance[node])

    def key(self, node: int) -> int:
        return int(node)

    def evaluate_scan(self, node: int, context: Any, heading_deg: float, scan_deg: float) -> tuple[float, float, Any]:
        raise ValueError(
            f"a scan of {scan_deg:g} degrees needs every turn's score at a place, and a per-node table keeps "
            "only the best turn: scan less than the whole circle live (scenefam run)"
        )

    def route_place(self, index: int) -> tuple[int, float, int]:
        k = min(max(int(index), 0), len(self.route.nodes) - 1)
        return int(self.route.nodes[k]), float(self.route.bearings_deg[k]), k
