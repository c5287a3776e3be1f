"""InfoMax (Baddeley, Graham, Husbands & Philippides 2012): a one-layer network trained once
through the route views to make its outputs independent; a familiar view gives small outputs.

As BoB robotics defines it (``include/navigation/infomax.h``, BrainsOnBoard/bob_robotics at
3b6dd9d, after Azevedo et al. 2023), with Baddeley et al.'s MATLAB (``infomax_init2``,
``infomax_learn2``) where the two agree: weights W (hidden M x inputs N) drawn standard normal,
each input's weights over the hidden units then set to zero mean and unit (population)
standard deviation. Each training view x, in route order: u = W x, y = tanh(u),
W <- W + eta (I - (y + u) u^T) W, with eta = rate / (N M) (BoB's, rate 0.97) or rate / N
(the MATLAB's, rate 0.001). Familiarity (novelty) is sum |u|. Inputs are z-scored per view
(BoB's ``Normalisation::ZScore``; its default and the MATLAB's divide by 255 instead).
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.models.base import FamiliarityModel, Learned, training_views
from scenefam.sensor import circular_mask


@dataclasses.dataclass(frozen=True)
class InfoMax(FamiliarityModel):
    """``learning_rate`` and ``rate_scaling``: BoB's current 0.97 over inputs x hidden units
    (``"inputs_hidden"``, the default), or Baddeley et al.'s MATLAB rate over the inputs only
    (``"inputs"``, with ``learning_rate=0.001`` as theirs). With z-scored inputs one view
    shrinks its own output by about ``learning_rate`` under BoB's scaling and by about
    ``learning_rate x hidden`` under the MATLAB's. ``hidden`` units: as many as inputs (theirs)
    by default. Inputs are the view's pixels (those inside the circle for polar views)."""

    learning_rate: float = 0.97
    rate_scaling: str = "inputs_hidden"
    hidden: int | None = None
    seed: int = 0

    name: ClassVar[str] = "infomax"
    units: ClassVar[str] = "sum of absolute hidden outputs"
    reference: ClassVar[str] = "Baddeley, Graham, Husbands & Philippides 2012"

    def __post_init__(self) -> None:
        if not (isinstance(self.learning_rate, (int, float)) and 0 < self.learning_rate < np.inf):
            raise ValueError(f"learning_rate={self.learning_rate!r} must be a positive finite number")
        _checks.choice("rate_scaling", self.rate_scaling, RATE_SCALINGS)
        if self.hidden is not None:
            _checks.integer("hidden", self.hidden, minimum=1, maximum=MAX_HIDDEN)
        _checks.integer("seed", self.seed, minimum=0)

    def learn(self, memory: ArrayLike, *, geometry: str) -> "InfoMaxLearned":
        mem = training_views(memory)
        pixels = input_pixels(mem.shape[1:], geometry)
        n_in = int(pixels.size)
        hidden = n_in if self.hidden is None else self.hidden
        if hidden * n_in > MAX_WEIGHTS:
            raise ValueError(
                f"hidden={hidden} units on {n_in} inputs make {hidden * n_in} weights; at most {MAX_WEIGHTS} "
                "(lower the resolution or give hidden=)"
            )
        weights = initial_weights(hidden, n_in, seed=self.seed)
        step = self.learning_rate / (n_in * hidden if self.rate_scaling == "inputs_hidden" else n_in)
        for i, x in enumerate(standardise(mem.reshape(len(mem), -1)[:, pixels])):
            with np.errstate(over="ignore", invalid="ignore"):  # divergence is reported below
                weights = infomax_update(weights, x, step)
            if not np.isfinite(weights).all():
                raise ValueError(
                    f"InfoMax diverged at training view {i + 1} of {len(mem)} with learning_rate="
                    f"{self.learning_rate!r} (rate_scaling={self.rate_scaling!r}): its weights are no longer "
                    "finite; give a smaller learning_rate (the MATLAB's is 0.001 with rate_scaling='inputs')"
                )
        return InfoMaxLearned(self, mem, geometry, weights, pixels)


RATE_SCALINGS = ("inputs_hidden", "inputs")
MAX_HIDDEN = 65536
MAX_WEIGHTS = 2**27  # 1 GiB of float64 weights


def input_pixels(shape: tuple[int, ...], geometry: str) -> np.ndarray:
    """Flat indices of the pixels a network reads: inside the circle for polar views."""
    height, width = shape
    if geometry == "polar":
        return np.flatnonzero(circular_mask(height).reshape(-1))
    return np.arange(height * width)


def standardise(rows: np.ndarray) -> np.ndarray:
    """Each row as float64 with zero mean and unit standard deviation (a flat row: zeros)."""
    x = rows.astype(np.float64)
    x -= x.mean(axis=1, keepdims=True)
    sd = x.std(axis=1, keepdims=True)
    return np.divide(x, sd, out=np.zeros_like(x), where=sd > 0)


def initial_weights(hidden: int, inputs: int, *, seed: int) -> np.ndarray:
    """(hidden, inputs) weights drawn standard normal as (inputs, hidden), each input's row set
    to zero mean and unit population standard deviation, then transposed."""
    w = np.random.default_rng(seed).standard_normal((inputs, hidden))
    w -= w.mean(axis=1, keepdims=True)
    return (w / w.std(axis=1, keepdims=True)).T.copy()


def infomax_update(weights: np.ndarray, x: np.ndarray, step: float) -> np.ndarray:
    """One training step of size ``step`` (the rate already scaled): W + step (W - (y + u) (u^T W)),
    which is W + step (I - (y + u) u^T) W without the M x M identity."""
    u = weights @ x
    y = np.tanh(u)
    return weights + step * (weights - np.outer(y + u, u @ weights))


class InfoMaxLearned(Learned):
    def __init__(
        self, model: InfoMax, memory: np.ndarray, geometry: str, weights: np.ndarray, pixels: np.ndarray
    ) -> None:
        super().__init__(model, memory, geometry)
        self.weights, self.pixels = weights, pixels

    @property
    def nbytes(self) -> int:
        return int(self.weights.nbytes)

    def scores(self, views: ArrayLike) -> np.ndarray:
        stack = self._views(views)
        out = np.empty(len(stack))
        for i in range(0, len(stack), 512):  # bounds the float64 copy of the inputs
            x = standardise(stack[i : i + 512].reshape(-1, stack.shape[1] * stack.shape[2])[:, self.pixels])
            out[i : i + 512] = np.abs(x @ self.weights.T).sum(axis=1)
        return out
