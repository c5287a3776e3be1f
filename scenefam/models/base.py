"""The seam every familiarity model plugs into: a frozen model (its options) learns a memory
from ordered training views; the learned state scores views, every rotation in one call.

Scores are oriented one way for every model: lower is more familiar (SAD, InfoMax's summed
absolute output, the mushroom body's output activity, a spectral distance), so the agent, the
threshold and the maps read any model as they read SAD. A sequential model also carries a
context (its place in the route) from one step to the next; the agent passes it along.
"""

from __future__ import annotations

import abc
import dataclasses
import functools
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.rotation import RotationMatch, angles_for_interval, rotations
from scenefam.sensor import SENSOR_GEOMETRIES


@dataclasses.dataclass(frozen=True)
class FamiliarityModel(abc.ABC):
    """A familiarity model's options (frozen, recorded with every result). ``learn`` returns
    its learned state; the model itself never changes."""

    name: ClassVar[str]
    #: What a score counts (lower is always more familiar).
    units: ClassVar[str]
    #: Where the model comes from.
    reference: ClassVar[str]

    @abc.abstractmethod
    def learn(self, memory: ArrayLike, *, geometry: str) -> "Learned":
        """Learn the ordered training views ``memory`` (M, H, W) uint8, each facing the way
        it was experienced."""

    def to_dict(self) -> dict:
        return {"name": self.name, **dataclasses.asdict(self)}

    def label(self) -> str:
        """The name, with the options that differ from the defaults: ``infomax(learning_rate=0.01)``."""
        changed = [
            f"{f.name}={getattr(self, f.name)!r}"
            for f in dataclasses.fields(self)
            if getattr(self, f.name) != f.default
        ]
        return f"{self.name}({', '.join(changed)})" if changed else self.name


def training_views(memory: ArrayLike) -> np.ndarray:
    """The training views a model learns: a stack of at least one uint8 view, contiguous."""
    mem = _checks.views("memory", memory)
    if mem.shape[0] == 0:
        raise ValueError("memory must hold at least one view; got 0")
    return np.ascontiguousarray(mem)


class Learned(abc.ABC):
    """A model's learned state over views of one shape and geometry."""

    #: Whether scores depend on a context the agent carries from step to step.
    sequential: ClassVar[bool] = False

    def __init__(self, model: FamiliarityModel, memory: np.ndarray, geometry: str):
        self.model = model
        self.geometry = _checks.choice("geometry", geometry, SENSOR_GEOMETRIES)
        self.shape = memory.shape[1:]
        self.size = int(memory.shape[0])
        self.training_views = memory

    @functools.cached_property
    def floor(self) -> float:
        """The mean score of the training views themselves, as they were learned: what a view
        scores when it is exactly familiar (0 for perfect memory; above 0 for InfoMax)."""
        return float(self.scores(self.training_views).mean(dtype=np.float64))

    @property
    @abc.abstractmethod
    def nbytes(self) -> int:
        """Bytes the learned state holds (the memory's size)."""

    @abc.abstractmethod
    def scores(self, views: ArrayLike) -> np.ndarray:
        """Each of ``views`` (n, H, W) as it stands, unturned: (n,) float64."""

    def rotation_scores(self, views: ArrayLike, angles_deg: ArrayLike) -> np.ndarray:
        """Each view turned right by each angle: (n, len(angles)) float64. The default turns
        every view once for all angles and scores the stack in one call."""
        stack = self._views(views)
        angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
        turned = rotations(stack, angles, geometry=self.geometry)
        return self.scores(turned.reshape(-1, *self.shape)).reshape(len(stack), len(angles))

    def search(self, views: ArrayLike, *, interval_deg: float = 1.0, chunk: int = 16) -> RotationMatch:
        """Each view's best score over turns at ``interval_deg`` and the turn that gives it
        (degrees right of the view's heading); ``memory_index`` is -1 for a model without
        stored views. Ties go to the turn nearest the tied turns' circular mean, then the
        smaller turn, right before left (``best_turns``)."""
        stack = self._views(views)
        angles = angles_for_interval(interval_deg)
        chunk = _checks.integer("chunk", chunk, minimum=1)
        best, bearing = [], []
        for i in range(0, len(stack), chunk):
            f, b = best_turns(self.rotation_scores(stack[i : i + chunk], angles), angles)
            best.append(f)
            bearing.append(b)
        if not best:
            return RotationMatch(np.empty(0), np.empty(0), np.empty(0, np.intp))
        fam = np.concatenate(best)
        return RotationMatch(fam, np.concatenate(bearing), np.full(len(fam), -1, np.intp))

    def table_digest(self) -> str | None:
        """What a per-node table of this state depends on, when that table is worth searching
        whole and caching (a context-free model whose search is the map itself): a digest of
        the learned state; None for a model whose table is searched node by node as a run asks.

        Returns
        -------
        str or None
            A hex digest, or None (the default).
        """
        return None

    def mean_score(self, views: ArrayLike) -> float:
        """The threshold's reference: the mean score of ``views`` (the surveyed views), unturned."""
        return float(self.scores(self._views(views)).mean(dtype=np.float64))

    def initial_context(self) -> Any:
        """The context an agent starts with (None for a model without one)."""
        return None

    def table(self, views: ArrayLike, *, interval_deg: float) -> "NodeTable":
        """What a lattice agent reads: each node's best score and bearing, computed for a node
        when it is first asked for (a run visits few of a survey's nodes)."""
        return LazyTable(self, self._views(views), interval_deg)

    def evaluate(self, view: ArrayLike, *, interval_deg: float, context: Any = None) -> tuple[float, float, Any]:
        """One view (H, W): (score, bearing, the context after choosing it)."""
        match = self.search(_checks.view("view", view)[None], interval_deg=interval_deg)
        return float(match.familiarity[0]), float(match.bearing_deg[0]), context

    def evaluate_turned(
        self, turned: ArrayLike, angles_deg: ArrayLike, *, context: Any = None, ties: str = "spread"
    ) -> tuple[float, float, Any]:
        """One place seen turned right by each of ``angles_deg``, by the camera itself
        (``scenefam.turned_views``: ``rotation_mode="sensor"``), as (len(angles), H, W):
        (score, bearing, context), each turned view scored as it stands; ties as ``best_turns``
        breaks them with ``ties``."""
        stack = self._views(turned)
        angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
        if len(angles) != len(stack):
            raise ValueError(f"{len(stack)} turned views but {len(angles)} angles; give one angle per view")
        best, bearing = best_turns(self.scores(stack)[None], angles, ties=ties)
        return float(best[0]), float(bearing[0]), context

    def _views(self, views: ArrayLike) -> np.ndarray:
        stack = _checks.views("views", views)
        if stack.shape[1:] != self.shape:
            raise ValueError(
                f"views are {stack.shape[1:]} but the model learned views of {self.shape}; they must agree"
            )
        return stack


class NodeTable(abc.ABC):
    """Per lattice node: (score, bearing, next context) given the agent's context."""

    @abc.abstractmethod
    def lookup(self, node: int, context: Any) -> tuple[float, float, Any]: ...


class MatchTable(NodeTable):
    """A table computed for every node at once (a quiver map); context is ignored."""

    def __init__(self, match: RotationMatch):
        self.match = match

    def lookup(self, node: int, context: Any) -> tuple[float, float, Any]:
        return float(self.match.familiarity[node]), float(self.match.bearing_deg[node]), context


class LazyTable(NodeTable):
    """A context-free model's table, each node searched when first asked for and kept."""

    def __init__(self, learned: Learned, views: np.ndarray, interval_deg: float):
        self.learned, self.views, self.interval = learned, views, interval_deg
        angles_for_interval(interval_deg)
        self._found: dict[int, tuple[float, float]] = {}

    def lookup(self, node: int, context: Any) -> tuple[float, float, Any]:
        if node not in self._found:
            m = self.learned.search(self.views[node : node + 1], interval_deg=self.interval)
            self._found[node] = (float(m.familiarity[0]), float(m.bearing_deg[0]))
        return (*self._found[node], context)


class TurnedTable(NodeTable):
    """Per node, the camera turned at that node (``rotation_mode="sensor"``): the node's raw
    panorama turned and imaged at every angle (``scenefam.turned_views``), each searched when
    first asked for; a sequence model's window is applied at each look-up."""

    def __init__(
        self, learned: Learned, panoramas: Any, config: Any, interval_deg: float, elevation_deg: tuple[float, float]
    ) -> None:
        self.learned, self.panoramas, self.config = learned, panoramas, config
        self.angles = angles_for_interval(interval_deg)
        self.elevation = (float(elevation_deg[0]), float(elevation_deg[1]))
        self._turned: dict[int, np.ndarray] = {}
        self._found: dict[int, tuple[float, float]] = {}

    def lookup(self, node: int, context: Any) -> tuple[float, float, Any]:
        from scenefam.sensor import turned_views

        if self.learned.sequential or node not in self._found:
            if node not in self._turned:
                self._turned[node] = turned_views(
                    self.panoramas[node], self.config, self.angles, elevation_deg=self.elevation
                )
            if self.learned.sequential:
                return self.learned.evaluate_turned(self._turned[node], self.angles, context=context)
            self._found[node] = self.learned.evaluate_turned(self._turned.pop(node), self.angles)[:2]
        return (*self._found[node], context)


#: How ``best_turns`` settles a tie: ``"spread"``, as ``scenefam.best_rotation`` does; ``"first"``,
#: the first tied turn in the order given (a scan's order: BoB's Ardin et al. 2016 port keeps the
#: first strictly lower difference, ``state_handler.cc``).
TIE_RULES = ("spread", "first")


def best_turns(scores: ArrayLike, angles_deg: ArrayLike, *, ties: str = "spread") -> tuple[np.ndarray, np.ndarray]:
    """Per row of ``scores`` (n, R) over turns ``angles_deg``: the smallest score and its turn.

    With ``ties="spread"`` ties are broken as ``scenefam.best_rotation`` breaks them, without a
    compass preference: the tied turn nearest the circular mean of the tied turns, then the
    smaller turn, right before left. With ``ties="first"``, the first tied turn in the order given.
    """
    _checks.choice("ties", ties, TIE_RULES)
    s = np.asarray(scores, dtype=np.float64)
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    best = s.min(axis=1)
    if ties == "first":
        return best, angles[s.argmin(axis=1)]
    tied = s == best[:, None]
    rad = np.radians(angles)
    c = (tied * np.cos(rad)).sum(axis=1)
    si = (tied * np.sin(rad)).sum(axis=1)
    spread = np.hypot(c, si) > 1e-9 * tied.sum(axis=1)
    mean = np.where(spread, np.degrees(np.arctan2(si, c)), 0.0)
    off = np.round(np.abs((angles[None, :] - mean[:, None] + 180.0) % 360.0 - 180.0), 9)
    turn = (angles + 180.0) % 360.0 - 180.0
    off = np.where(tied, off, np.inf)
    nearest = off == off.min(axis=1)[:, None]
    key = np.where(nearest, np.abs(turn)[None, :] * 2.0 + (turn < 0)[None, :], np.inf)
    pick = key.argmin(axis=1)
    return best, angles[pick]
