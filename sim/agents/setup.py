"""What every run on one landscape, route and tracker shares (``TrackSetup``: views, memory,
learned model, per-node table, threshold), as ``scenefam track`` and the GUI build it, and the
record of one run."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

import scenefam
from scenefam.config import TrackerConfig
from scenefam.models import Learned
from scenefam.tracking import LandscapeSource, Route, familiarity_threshold, training_memory
from sim.agents.caches import PAPERS_MODEL, search_in_blocks, survey_table, survey_views

MATCH_BLOCK = 32  # nodes a model's map searches between reports: a slow model's seconds, not minutes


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
        found = self.table
        if not isinstance(found, scenefam.RotationMatch):
            found = search_in_blocks(
                self.learned,
                self.views,
                interval_deg=self.interval_deg,
                block=MATCH_BLOCK,
                progress=progress,
                what="the map of every node",
            )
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
    views = survey_views(land, config, progress=progress)
    lattice = land.lattice()
    memory = training_memory(
        views if memory_views is None else memory_views,
        route,
        geometry=config.geometry,
        lattice=lattice,
        learning_walk=tracker.learning_walk,
    )
    learned = tracker.model.learn(memory, geometry=config.geometry)
    table = survey_table(land, views, learned, config=config, interval_deg=tracker.interval_deg, progress=progress)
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
    learned = (model or PAPERS_MODEL).learn(memory, geometry=geometry)
    table = learned.table(views, interval_deg=interval_deg)
    return LandscapeSource(lattice, getattr(table, "match", table), route, route_xy=route_xy)
