"""InfoMax (Baddeley, Graham, Husbands & Philippides 2012): a one-layer network trained once
through the route views to make its outputs independent; a familiar view gives small outputs.

Weights W (hidden x inputs) start uniform in [-0.5, 0.5], each row then set to zero mean and
unit standard deviation. Each training view x, in route order: u = W x, y = tanh(u),
W <- W + (rate / inputs) (W - (y + u) (u^T W)). Familiarity (novelty) is sum |u|.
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
    """``learning_rate`` is Baddeley et al.'s 0.001, divided by the number of inputs inside the
    update as their MATLAB code divides it (the scaling BoB robotics adopted after its weights
    diverged with an unscaled rate). ``hidden`` units: as many as inputs (theirs) by default.
    Inputs are the view's pixels (those inside the circle for polar views), each view scaled
    to zero mean and unit standard deviation."""

    learning_rate: float = 0.001
    hidden: int | None = None
    seed: int = 0

    name: ClassVar[str] = "infomax"
    units: ClassVar[str] = "sum of absolute hidden outputs"
    reference: ClassVar[str] = "Baddeley, Graham, Husbands & Philippides 2012"

    def __post_init__(self) -> None:
        if not (isinstance(self.learning_rate, (int, float)) and 0 < self.learning_rate < np.inf):
            raise ValueError(f"learning_rate={self.learning_rate!r} must be a positive finite number")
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
        for i, x in enumerate(standardise(mem.reshape(len(mem), -1)[:, pixels])):
            with np.errstate(over="ignore", invalid="ignore"):  # divergence is reported below
                weights = infomax_update(weights, x, self.learning_rate)
            if not np.isfinite(weights).all():
                raise ValueError(
                    f"InfoMax diverged at training view {i + 1} of {len(mem)} with learning_rate="
                    f"{self.learning_rate!r}: its weights are no longer finite; give a smaller learning_rate"
                )
        return InfoMaxLearned(self, mem, geometry, weights, pixels)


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
    w = np.random.default_rng(seed).uniform(-0.5, 0.5, size=(hidden, inputs))
    w -= w.mean(axis=1, keepdims=True)
    return w / w.std(axis=1, keepdims=True)


def infomax_update(weights: np.ndarray, x: np.ndarray, learning_rate: float) -> np.ndarray:
    """One training step: W + (rate / inputs) (W - (y + u) (u^T W))."""
    u = weights @ x
    y = np.tanh(u)
    return weights + (learning_rate / weights.shape[1]) * (weights - np.outer(y + u, u @ weights))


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
