"""Perfect memory (the paper's: every training view kept, familiarity the smallest SAD over
them and over turns) and sequence memory (the same, searched only in a window of route views
around the agent's place in the route; Kagioulis, Philippides, Graham & Knight 2021)."""

from __future__ import annotations

import dataclasses
import hashlib
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.models.base import FamiliarityModel, Learned, MatchTable, NodeTable, best_turns, training_views
from scenefam.rotation import RotationMatch, angles_for_interval, rotation_search, rotations
from scenefam.sad import min_sad, sad_matrix


@dataclasses.dataclass(frozen=True)
class PerfectMemory(FamiliarityModel):
    """Every training view kept as it was seen; a view's score is its smallest SAD against
    them (Gaffin & Brayfield 2016, after Baddeley et al. 2012's perfect memory)."""

    name: ClassVar[str] = "perfect_memory"
    units: ClassVar[str] = "SAD (gray levels summed over pixels)"
    reference: ClassVar[str] = "Gaffin & Brayfield 2016; Baddeley, Graham, Husbands & Philippides 2012"

    def learn(self, memory: ArrayLike, *, geometry: str) -> "PerfectLearned":
        return PerfectLearned(self, training_views(memory), geometry)


class PerfectLearned(Learned):
    """The memory itself: the rotation search is the core's (``scenefam.rotation_search``), so
    results equal the paper's algorithm exactly, memory indices and ties included."""

    @property
    def memory(self) -> np.ndarray:
        """The training views themselves: perfect memory's whole learned state."""
        return self.training_views

    @property
    def nbytes(self) -> int:
        return int(self.memory.nbytes)

    @property
    def floor(self) -> float:
        """0: every training view is in the memory, so it matches itself exactly."""
        return 0.0

    def scores(self, views: ArrayLike) -> np.ndarray:
        return min_sad(self._views(views), self.memory)[0].astype(np.float64)

    def rotation_scores(self, views: ArrayLike, angles_deg: ArrayLike) -> np.ndarray:
        stack = self._views(views)
        angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
        turned = rotations(stack, angles, geometry=self.geometry).reshape(-1, *self.shape)
        return sad_matrix(turned, self.memory).min(axis=1).reshape(len(stack), len(angles)).astype(np.float64)

    def table_digest(self) -> str | None:
        """The memory's bytes and shape: its table is the quiver map, searched whole and cached
        (None for a sequential memory, whose answer depends on the agent's context)."""
        if self.sequential:
            return None
        return hashlib.sha256(self.memory.tobytes() + repr(self.memory.shape).encode()).hexdigest()

    def search(self, views: ArrayLike, *, interval_deg: float = 1.0, chunk: int = 16) -> RotationMatch:
        return rotation_search(
            self._views(views), self.memory, interval_deg=interval_deg, geometry=self.geometry, chunk=chunk
        )

    def mean_score(self, views: ArrayLike) -> float:
        """The paper's: the mean SAD of every surveyed view against every training view."""
        return float(sad_matrix(self._views(views), self.memory).mean(dtype=np.float64))

    def table(self, views: ArrayLike, *, interval_deg: float) -> NodeTable:
        return MatchTable(self.search(views, interval_deg=interval_deg))

    def per_memory(self, views: ArrayLike, *, interval_deg: float) -> tuple[np.ndarray, np.ndarray]:
        """Each view's best SAD over turns against each memory view apart, and that turn: two
        (n, M) arrays (ties as ``best_turns`` breaks them, for each memory view)."""
        stack = self._views(views)
        angles = angles_for_interval(interval_deg)
        turned = rotations(stack, angles, geometry=self.geometry).reshape(len(stack), len(angles), *self.shape)
        return self._per_memory_of(turned, angles)

    def _per_memory_of(
        self, turned: np.ndarray, angles: np.ndarray, ties: str = "spread"
    ) -> tuple[np.ndarray, np.ndarray]:
        """``per_memory`` from each view's turns (n, R, H, W) at ``angles``."""
        n, r, m = turned.shape[0], turned.shape[1], self.size
        per = sad_matrix(turned.reshape(-1, *self.shape), self.memory).reshape(n, r, m).transpose(0, 2, 1)
        best, bearing = best_turns(per.reshape(n * m, r), angles, ties=ties)
        return best.reshape(n, m), bearing.reshape(n, m)


WINDOW_POLICIES = ("fixed", "adaptive")


@dataclasses.dataclass(frozen=True)
class SequenceMemory(FamiliarityModel):
    """Perfect memory searched only over ``window`` route views centred on the agent's place
    in the route, which moves to each chosen view's best match; the agent starts at the
    route's first view. ``adaptive``: the window widens by ``step`` (to ``max_window``) when a
    chosen view matches worse than the one before, and narrows by ``step`` (to
    ``min_window``) when it matches better. The window sizes are scenefam's defaults, not
    values from Kagioulis et al."""

    window: int = 15
    policy: str = "fixed"
    min_window: int = 7
    max_window: int = 41
    step: int = 4

    name: ClassVar[str] = "sequence_memory"
    units: ClassVar[str] = "SAD (gray levels summed over pixels)"
    reference: ClassVar[str] = "Kagioulis, Philippides, Graham & Knight 2021"

    def __post_init__(self) -> None:
        _checks.choice("policy", self.policy, WINDOW_POLICIES)
        for field in ("window", "min_window", "max_window", "step"):
            _checks.integer(field, getattr(self, field), minimum=1)
        if not self.min_window <= self.window <= self.max_window:
            raise ValueError(
                f"window={self.window} must lie in min_window..max_window ({self.min_window}..{self.max_window})"
            )

    def learn(self, memory: ArrayLike, *, geometry: str) -> "SequenceLearned":
        return SequenceLearned(self, training_views(memory), geometry)


class SequenceLearned(PerfectLearned):
    """The ordered memory; context is (place in the route, window width, last chosen score)."""

    sequential: ClassVar[bool] = True
    model: SequenceMemory

    def initial_context(self) -> tuple[int, int, float]:
        return (0, self.model.window, np.inf)

    def window(self, context: tuple[int, int, float]) -> tuple[int, int]:
        """The memory indices [lo, hi) searched in ``context``."""
        place, width, _ = context
        lo = max(0, place - width // 2)
        return lo, min(self.size, lo + width)

    def choose(
        self, best: np.ndarray, bearing: np.ndarray, context: tuple[int, int, float]
    ) -> tuple[float, float, Any]:
        """From one view's per-memory scores: the window's best (lowest index on a tie), its
        turn and the context after choosing it."""
        lo, hi = self.window(context)
        k = lo + int(np.argmin(best[lo:hi]))
        score = float(best[k])
        _, width, last = context
        if self.model.policy == "adaptive":
            if score > last:
                width = min(self.model.max_window, width + self.model.step)
            elif score < last:
                width = max(self.model.min_window, width - self.model.step)
        return score, float(bearing[k]), (k, width, score)

    def table(self, views: ArrayLike, *, interval_deg: float) -> NodeTable:
        return SequenceTable(self, self._views(views), interval_deg)

    def evaluate_turned(
        self, turned: ArrayLike, angles_deg: ArrayLike, *, context: Any = None, ties: str = "spread"
    ) -> tuple[float, float, Any]:
        """The camera's turns of one place (``Learned.evaluate_turned``), matched in the window."""
        stack = self._views(turned)
        angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
        if len(angles) != len(stack):
            raise ValueError(f"{len(stack)} turned views but {len(angles)} angles; give one angle per view")
        best, bearing = self._per_memory_of(stack[None], angles, ties)
        return self.choose(best[0], bearing[0], self.initial_context() if context is None else context)

    def evaluate(self, view: ArrayLike, *, interval_deg: float, context: Any = None) -> tuple[float, float, Any]:
        """One view's best match in the window of ``context`` (None: the route's start)."""
        best, bearing = self.per_memory(_checks.view("view", view)[None], interval_deg=interval_deg)
        return self.choose(best[0], bearing[0], self.initial_context() if context is None else context)


class SequenceTable(NodeTable):
    """Per node, the per-memory scores (computed when the node is first asked for); the window
    is applied at each look-up."""

    def __init__(self, learned: SequenceLearned, views: np.ndarray, interval_deg: float):
        self.learned, self.views, self.interval = learned, views, interval_deg
        angles_for_interval(interval_deg)
        self._found: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def lookup(self, node: int, context: Any) -> tuple[float, float, Any]:
        if node not in self._found:
            best, bearing = self.learned.per_memory(self.views[node : node + 1], interval_deg=self.interval)
            self._found[node] = (best[0], bearing[0])
        context = self.learned.initial_context() if context is None else context
        return self.learned.choose(*self._found[node], context)
