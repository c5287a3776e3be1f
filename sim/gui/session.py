"""One browser tab's state for ``scenefam gui``, without any web code: the survey file chosen
among those given, the settings, the route and start placed on the map, the shared per-node
table, and a run that advances one step at a time. Bad input raises ``GuiError``, whose
message the page shows as it is."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

import scenefam
from scenefam.errors import ScenefamError
from scenefam.models import make_model
from scenefam.tracking import iter_track, route_from_waypoints


class GuiError(ScenefamError, ValueError):
    """A user's input the page refuses, said so that a user can act on it."""


# The panel's label of each field a config names in its refusal ("resolution=1 is out of range").
_LABELS = {
    "resolution": "sensor N",
    "levels": "gray levels",
    "geometry": "geometry",
    "filter": "filter",
    "model": "familiarity model",
    "divisor": "threshold divisor",
    "interval_deg": "rotation interval",
    "views": "considered views",
    "max_steps": "max steps",
    "heading_policy": "heading policy",
    "edge_policy": "edge policy",
    "threshold_reference": "threshold reference",
}


def _labelled(exc: Exception) -> str:
    text = str(exc)
    field = re.match(r"(\w+)=", text)
    label = _LABELS.get(field.group(1)) if field else None
    return f"{label}: {text}" if label else text


@dataclasses.dataclass(frozen=True)
class GuiSettings:
    """The paper's control panel (Fig 6) and the tracker's policies. Its values are checked by
    the configs they make (``SensorConfig``, the model registry, ``TrackerConfig``), each
    refusal said with the panel's label; the panel adds one rule, the paper's 3 or 5 views."""

    resolution: int = 20
    levels: int = 10
    geometry: str = "polar"
    interval: int = 2
    divisor: float = 4.0
    views: int = 5
    heading_policy: str = "best_bearing"
    edge_policy: str = "stop"
    reference: str = "mean_sad"
    max_steps: int = 500
    model: str = "perfect_memory"
    filter: str = "none"

    def checked(self) -> "GuiSettings":
        problems = []
        for part in (self.sensor, lambda: make_model(self.model)):
            try:
                part()
            except (TypeError, ValueError) as exc:
                problems.append(_labelled(exc))
        if self.views not in (3, 5):
            problems.append(f"considered views: views={self.views} must be 3 or 5 (the paper's panel)")
        if not problems:
            try:
                self.tracker()
            except (TypeError, ValueError) as exc:
                problems.append(_labelled(exc))
        if problems:
            raise GuiError("; ".join(problems))
        return self

    def sensor(self) -> scenefam.SensorConfig:
        return scenefam.SensorConfig(
            resolution=self.resolution, levels=self.levels, geometry=self.geometry, filter=self.filter
        )

    def tracker(self) -> scenefam.TrackerConfig:
        """The one tracker config these settings make (its own checks name any bad value)."""
        return scenefam.TrackerConfig(
            sensor=self.sensor(),
            model=make_model(self.model),
            interval_deg=float(self.interval),
            divisor=self.divisor,
            views=self.views,
            max_steps=self.max_steps,
            heading_policy=self.heading_policy,
            edge_policy=self.edge_policy,
            threshold_reference=self.reference,
        )


def survey_names(paths) -> dict[str, Path]:
    """The surveys a page may open, by file name (two files of one name: refused)."""
    out = {}
    for p in map(Path, paths):
        if p.name in out:
            raise ValueError(f"two surveys are named {p.name} ({out[p.name]} and {p}); give files of distinct names")
        out[p.name] = p
    return out


def parse_route_text(text: str) -> list[tuple[int, int]]:
    """'transect,point; transect,point; ...' as nodes; GuiError saying which part is wrong."""
    nodes = []
    for k, part in enumerate(p for p in text.replace("\n", ";").split(";") if p.strip()):
        try:
            t, p = (int(v) for v in part.split(","))
        except ValueError:
            raise GuiError(
                f"route point {k + 1} {part.strip()!r} is not 'transect,point' (two whole numbers)"
            ) from None
        nodes.append((t, p))
    return nodes


class GuiSession:
    """Holds what one tab works on. Heavy work (``setup``) is memoised per survey file, sensor,
    route and interval, and also cached on disk beside the survey file by ``sim.agents.caches``."""

    def __init__(self, surveys: dict[str, Path]):
        self.surveys = dict(surveys)
        self.name: str | None = None
        self.height: float | None = None  # the level shown of a survey at several camera heights
        self.heights: tuple[float, ...] = ()
        self.lattice = None
        self.waypoints: list[tuple[int, int]] = []
        self.start: tuple[int, int] | None = None
        self._setups: dict = {}
        self._views: dict = {}

    def open(self, name: str, *, height: float | None = None) -> None:
        """Open one of the surveys given (by file name; anything else, a path included, is
        refused) at one of its camera heights (None: the lowest)."""
        from sim.io.survey_file import SurveyFileError, open_survey_file, survey_heights

        if name not in self.surveys:
            raise GuiError(f"unknown survey file {name!r}: this page serves only {', '.join(sorted(self.surveys))}")
        try:
            heights = survey_heights(self.surveys[name])
            level = heights[0] if height is None and heights else height
            with open_survey_file(self.surveys[name], height=level) as land:
                lattice = land.lattice()
        except SurveyFileError as exc:
            raise GuiError(str(exc)) from None
        self.name, self.lattice, self.height, self.heights = name, lattice, level, heights
        self.waypoints, self.start = [], None

    def _need_open(self):
        if self.lattice is None:
            raise GuiError("no survey file is open")
        return self.lattice

    def snap(self, x: float, y: float) -> tuple[int, int]:
        """The node nearest (x, y) metres."""
        lattice = self._need_open()
        k = int(np.argmin(np.hypot(lattice.xy[:, 0] - x, lattice.xy[:, 1] - y)))
        return int(lattice.transects[k]), int(lattice.points[k])

    def node_xy(self, node) -> tuple[float, float]:
        lattice = self._need_open()
        x, y = lattice.xy[lattice.index(*node)]
        return float(x), float(y)

    def add_waypoint(self, x: float, y: float) -> tuple[int, int]:
        node = self.snap(x, y)
        if not self.waypoints or self.waypoints[-1] != node:
            self.waypoints.append(node)
        return node

    def set_waypoints(self, nodes) -> None:
        lattice = self._need_open()
        for t, p in nodes:
            try:
                lattice.index(t, p)
            except ValueError as exc:
                raise GuiError(str(exc)) from None
        self.waypoints = [tuple(n) for n in nodes]

    def route(self):
        lattice = self._need_open()
        if len(self.waypoints) < 2:
            raise GuiError(
                f"a route needs at least two points; it has {len(self.waypoints)}: click on the map to add them"
            )
        try:
            return route_from_waypoints(lattice, self.waypoints)
        except ValueError as exc:
            raise GuiError(f"the route cannot be followed on this lattice: {exc}") from None

    def start_node(self) -> tuple[int, int]:
        """The start placed on the map, or the route's first point."""
        return self.start if self.start is not None else self.waypoints[0]

    @property
    def world(self):
        """The world the open survey file was surveyed in (its file's record), for the plan; None
        for a file that does not hold one (an imported camera database)."""
        from sim.io.survey_file import open_survey_file
        from worlds.spec import WorldSpecError
        from worlds.specload import world_from_record

        if self.name is None:
            return None
        with open_survey_file(self.surveys[self.name], height=self.height) as land:
            record = land.metadata.get("world")
        if not isinstance(record, dict) or "spaces" not in record:
            return None
        try:
            return world_from_record(record, source=self.name)
        except WorldSpecError:
            return None

    def views(self, settings: GuiSettings, *, progress=None) -> np.ndarray:
        from sim.agents.caches import survey_views
        from sim.io.survey_file import open_survey_file

        key = (self.name, self.height, settings.sensor())
        if key not in self._views:
            with open_survey_file(self.surveys[self.name], height=self.height) as land:
                self._views[key] = survey_views(land, settings.sensor(), progress=progress)
        return self._views[key]

    def setup(self, settings: GuiSettings, *, progress=None):
        """The shared setup of a run (``sim.agents.setup.track_setup``, as ``scenefam track`` makes it)."""
        from sim.agents.setup import track_setup
        from sim.io.survey_file import open_survey_file

        tracker = settings.checked().tracker()
        route = self.route()
        # the agent's own options do not change the setup
        key = (self.name, self.height, tuple(self.waypoints), dataclasses.replace(tracker, views=5, max_steps=1))
        if key not in self._setups:
            with open_survey_file(self.surveys[self.name], height=self.height) as land:
                setup = track_setup(land, route, tracker, progress=progress)
            setup.full_match(progress)  # the maps and the monitor read it: made here, off the page's thread
            self._setups[key] = setup
        return self._setups[key]

    def begin(self, setup, settings: GuiSettings) -> "Run":
        start = self.start_node()
        try:
            node = setup.lattice.index(*start)
        except ValueError as exc:
            raise GuiError(f"start: {exc}") from None
        walk = iter_track(
            setup.source,
            start=node,
            heading_deg=setup.heading_deg,
            threshold=setup.threshold,
            **settings.tracker().agent(),
        )
        return Run(setup, start, node, walk, geometry=settings.geometry, waypoints=self.waypoints, survey=self.name)


class Run:
    """A run in progress: ``advance()`` takes one step; ``result`` is set when it ends. What it
    was started with (its route's waypoints, its survey file) is frozen with it, so its record
    says what it ran whatever the page shows later."""

    def __init__(self, setup, start, node, walk, *, geometry: str, waypoints=(), survey: str | None = None):
        self.setup, self.start, self._walk, self.geometry = setup, start, walk, geometry
        self.waypoints, self.survey = tuple(tuple(w) for w in waypoints), survey
        self.position, self.steps, self.result = node, [], None

    def advance(self):
        """One step (returns it), or None once the run has ended."""
        if self.result is not None:
            return None
        try:
            step = next(self._walk)
        except StopIteration as done:
            self.result = done.value
            return None
        self.steps.append(step)
        self.position = step.considered[step.chosen].position
        return step

    def monitor(self, node: int) -> np.ndarray:
        """The familiarity monitor: SAD of ``node``'s view, turned to its best bearing, against
        every training view in route order."""
        views, memory = self.setup.views, self.setup.memory
        turn = float(self.setup.match.bearing_deg[node])
        turned = scenefam.rotations(views[node][None], [turn], geometry=self.geometry)[0]
        return scenefam.sad_matrix(turned, memory)[0]

    def record(self) -> dict:
        from sim.agents.setup import run_record

        if self.result is None:
            raise GuiError("the run has not ended yet")
        return run_record(self.setup.lattice, self.start, self.result)
