"""The mushroom body of Ardin, Peng, Mangan, Lagogiannis & Webb (2016), as a rate model:
view pixels drive projection neurons; each Kenyon cell sums a few random ones; the most
driven share of cells is active (sparse code); learning depresses the active cells' weights
onto one output neuron, whose activity is the view's novelty (low is familiar).

Ardin's input is the camera image inverted (BoB robotics' ``snapshot_processor_ardin.cc``
inverts the green channel before CLAHE), so dark vegetation drives the projection neurons,
not the bright sky: in scenefam that is the sensor's ``SensorConfig(invert=True)``, applied to
the panorama before the lens, as BoB applies it for every model. (Inverting the view inside the
model instead would make the black that a rotated polar view brings in from outside its circle
the strongest input.) Drives are exact integer sums, so cells tie; at the active share's
cut-off the lower-indexed tied cells are active, exactly ``active_cells`` of them (a fixed
firing threshold would instead let every tied cell fire).

What the rate version drops from the paper's spiking model: Izhikevich neuron dynamics and
spike timing, the dopamine-gated STDP window, synaptic noise, and the Kenyon cells' fixed
firing threshold (a k-winners rule keeps the active share exact instead).
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numba
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.budget import check_bytes
from scenefam.models.base import FamiliarityModel, Learned, training_views
from scenefam.models.infomax import input_pixels

# Ten times Ardin et al.'s cells, and ten times their inputs a cell: room to explore, while one
# search (360 turns of 16 views) stays within minutes and the memory budget.
MAX_KENYON_CELLS = 200_000
MAX_INPUTS_PER_CELL = 100
_BLOCK = 512  # views driven at a time: bounds the (cells, views) drive array


@dataclasses.dataclass(frozen=True)
class MushroomBody(FamiliarityModel):
    """``kenyon_cells`` and ``inputs_per_cell``: Ardin et al.'s 20,000 and 10.
    ``active_fraction``: the share of cells active per view (scenefam's 1%; theirs followed
    from a firing threshold). ``depression``: the share by which a learned active cell's
    output weight falls (1: to zero after one view, the limit of their learning rule)."""

    kenyon_cells: int = 20000
    inputs_per_cell: int = 10
    active_fraction: float = 0.01
    depression: float = 1.0
    seed: int = 0

    name: ClassVar[str] = "mushroom_body"
    units: ClassVar[str] = "output neuron activity (summed weights of active Kenyon cells)"
    reference: ClassVar[str] = "Ardin, Peng, Mangan, Lagogiannis & Webb 2016"

    def __post_init__(self) -> None:
        _checks.integer("kenyon_cells", self.kenyon_cells, minimum=1, maximum=MAX_KENYON_CELLS)
        _checks.integer("inputs_per_cell", self.inputs_per_cell, minimum=1, maximum=MAX_INPUTS_PER_CELL)
        if not (isinstance(self.active_fraction, (int, float)) and 0 < self.active_fraction <= 1):
            raise ValueError(f"active_fraction={self.active_fraction!r} must be in (0, 1]")
        if not (isinstance(self.depression, (int, float)) and 0 < self.depression <= 1):
            raise ValueError(f"depression={self.depression!r} must be in (0, 1]")
        _checks.integer("seed", self.seed, minimum=0)

    @property
    def active_cells(self) -> int:
        return max(1, int(round(self.active_fraction * self.kenyon_cells)))

    def learn(self, memory: ArrayLike, *, geometry: str) -> "MushroomLearned":
        mem = training_views(memory)
        cells, block = self.kenyon_cells, min(len(mem), _BLOCK)
        check_bytes(  # the connections as drawn (int64) and kept (int32), the weights, a block's drives and ranks
            cells * (12.0 * self.inputs_per_cell + 8 + 24 * block),
            what=f"a mushroom body of kenyon_cells={cells:,} with inputs_per_cell={self.inputs_per_cell}",
            hint="fewer Kenyon cells or inputs per cell",
        )
        pixels = input_pixels(mem.shape[1:], geometry)
        rng = np.random.default_rng(self.seed)
        connections = rng.integers(0, pixels.size, size=(self.kenyon_cells, self.inputs_per_cell)).astype(np.int32)
        learned = MushroomLearned(self, mem, geometry, pixels, connections)
        for start in range(0, len(mem), _BLOCK):  # in blocks: one view's depression does not change another's code
            for active in learned.active(mem[start : start + _BLOCK]):
                learned.weights[active] *= 1.0 - self.depression
        return learned


class MushroomLearned(Learned):
    def __init__(
        self, model: MushroomBody, memory: np.ndarray, geometry: str, pixels: np.ndarray, connections: np.ndarray
    ) -> None:
        super().__init__(model, memory, geometry)
        self.pixels, self.connections = pixels, connections
        self.weights = np.ones(model.kenyon_cells)
        self.k = model.active_cells

    @property
    def nbytes(self) -> int:
        return int(self.weights.nbytes + self.connections.nbytes)

    def drive(self, views: np.ndarray) -> np.ndarray:
        """Each Kenyon cell's input for each view, the sum of its pixels' gray levels: (n, cells)."""
        return self._drive(views).T

    def _drive(self, views: np.ndarray) -> np.ndarray:
        # Raw gray levels, summed exactly: scaling a view to zero mean and unit variance is
        # monotone, so it would not change which cells are the most driven, and exact sums
        # make ties between cells real ties (settled by index), not rounding noise.
        x = views.reshape(len(views), -1)[:, self.pixels].astype(np.float64)
        out = np.empty((len(self.connections), len(views)))
        _drive(np.ascontiguousarray(x.T), self.connections, out)
        return out

    def active(self, views: np.ndarray) -> np.ndarray:
        """Indices of the ``k`` most driven cells for each view: (n, k), exactly ``k``; among
        cells tied at the boundary, the lower indices."""
        drive = self.drive(self._views(views))
        return np.sort(np.argsort(-drive, axis=1, kind="stable")[:, : self.k], axis=1)

    def scores(self, views: ArrayLike) -> np.ndarray:
        """The output neuron's activity: the summed weights of each view's active cells (the
        same active set as ``active``, found without sorting)."""
        stack = self._views(views)
        out = np.empty(len(stack))
        for i in range(0, len(stack), _BLOCK):  # bounds the (cells, views) drive array
            _novelty(self._drive(stack[i : i + _BLOCK]), self.weights, self.k, out[i : i + _BLOCK])
        return out


@numba.njit(parallel=True, nogil=True, cache=True)
def _drive(x_by_pixel: np.ndarray, connections: np.ndarray, out: np.ndarray) -> None:
    # cell-major with views innermost, so each sampled pixel adds a contiguous row of views
    n_cells, per = connections.shape
    n_views = x_by_pixel.shape[1]
    for c in numba.prange(n_cells):
        acc = out[c]
        for v in range(n_views):
            acc[v] = 0.0
        for j in range(per):
            src = x_by_pixel[connections[c, j]]
            for v in range(n_views):
                acc[v] += src[v]


@numba.njit(nogil=True, cache=True)
def _novelty(drive: np.ndarray, weights: np.ndarray, k: int, out: np.ndarray) -> None:
    # Drives are whole gray-level sums, so the k-th largest of each view comes from a histogram
    # of its drives; then the weights of the cells above it and of the lowest-indexed cells at
    # it until k are active. Cell-major passes read the (cells, views) array in order.
    n_cells, n_views = drive.shape
    top = 0
    for c in range(n_cells):
        for v in range(n_views):
            top = max(top, int(drive[c, v]))
    counts = np.zeros((n_views, top + 1), np.int64)
    for c in range(n_cells):
        for v in range(n_views):
            counts[v, int(drive[c, v])] += 1
    kth = np.empty(n_views, np.int64)
    need = np.empty(n_views, np.int64)  # how many cells at the k-th value are active
    for v in range(n_views):
        above = 0
        level = top
        while above + counts[v, level] < k:
            above += counts[v, level]
            level -= 1
        kth[v], need[v] = level, k - above
    out[:] = 0.0
    for c in range(n_cells):
        for v in range(n_views):
            d = int(drive[c, v])
            if d > kth[v]:
                out[v] += weights[c]
            elif d == kth[v] and need[v] > 0:
                out[v] += weights[c]
                need[v] -= 1
