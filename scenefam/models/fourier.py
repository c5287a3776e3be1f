"""A rotation-invariant baseline: each view as the amplitudes of the low azimuthal harmonics of
its rings (a turn shifts a ring's samples, which changes only the phases), matched without any
rotation search (after Stürzl & Mallot 2006, "Efficient visual homing based on Fourier
transformed panoramic images"). The bearing comes from the phase: the circular
cross-correlation of the view with its best memory view, over all rings at once.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.models.base import FamiliarityModel, Learned, training_views
from scenefam.rotation import RotationMatch, angles_for_interval


@dataclasses.dataclass(frozen=True)
class FourierAmplitude(FamiliarityModel):
    """``harmonics``: the azimuthal harmonics 0..harmonics whose amplitudes describe a ring
    (scenefam's default; Stürzl & Mallot kept the lowest few)."""

    harmonics: int = 8

    name: ClassVar[str] = "fourier"
    units: ClassVar[str] = "sum of absolute differences of ring harmonic amplitudes"
    reference: ClassVar[str] = "Stürzl & Mallot 2006"

    def __post_init__(self) -> None:
        _checks.integer("harmonics", self.harmonics, minimum=1, maximum=1024)

    def learn(self, memory: ArrayLike, *, geometry: str) -> "FourierLearned":
        if geometry == "field":
            raise ValueError(
                "the Fourier model needs views of the whole circle (geometry 'polar' or 'cylindrical'); "
                "a field view (geometry='field') covers part of it"
            )
        mem = training_views(memory)
        return FourierLearned(self, mem, geometry)


def ring_samples(views: np.ndarray, geometry: str) -> np.ndarray:
    """Each view as rings (n, rings, azimuths) float64, azimuth clockwise from the heading:
    a cylindrical view's rows; a polar view sampled (nearest pixel) on circles of radius
    0.5, 1.5, ... pixels at 4 N azimuths."""
    stack = np.asarray(views, dtype=np.float64)
    if geometry == "cylindrical":
        return stack
    size = stack.shape[-1]
    radii = np.arange(size // 2) + 0.5
    azimuth = np.radians(np.arange(4 * size) * 360.0 / (4 * size))
    dx = radii[:, None] * np.sin(azimuth)[None, :]
    dy = radii[:, None] * np.cos(azimuth)[None, :]
    col = np.clip(np.rint(dx + size / 2 - 0.5).astype(int), 0, size - 1)
    row = np.clip(np.rint(size / 2 - 0.5 - dy).astype(int), 0, size - 1)
    return stack[:, row, col]


class FourierLearned(Learned):
    model: FourierAmplitude

    def __init__(self, model: FourierAmplitude, memory: np.ndarray, geometry: str):
        super().__init__(model, memory, geometry)
        rings = ring_samples(memory, geometry)
        self.azimuths = rings.shape[-1]
        self.spectra = np.fft.rfft(rings, axis=-1)
        self.amplitudes = self._amplitudes(self.spectra)

    @property
    def nbytes(self) -> int:
        return int(self.amplitudes.nbytes + self.spectra.nbytes)

    def _amplitudes(self, spectra: np.ndarray) -> np.ndarray:
        return np.abs(spectra[..., : self.model.harmonics + 1]).reshape(len(spectra), -1)

    def _distances(self, spectra: np.ndarray) -> np.ndarray:
        a = self._amplitudes(spectra)
        return np.abs(a[:, None, :] - self.amplitudes[None, :, :]).sum(axis=2)

    def scores(self, views: ArrayLike) -> np.ndarray:
        spectra = np.fft.rfft(ring_samples(self._views(views), self.geometry), axis=-1)
        return self._distances(spectra).min(axis=1)

    def evaluate_turned(
        self, turned: ArrayLike, angles_deg: ArrayLike, *, context: Any = None, ties: str = "spread"
    ) -> tuple[float, float, Any]:
        """Rotation-invariant: the unturned view (the turn at angle 0) is enough; its bearing
        comes from the phases, on the angles' grid, which must be the whole circle (no tie between
        turns arises, so ``ties`` has nothing to settle)."""
        stack = self._views(turned)
        angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
        zero = np.flatnonzero(np.isclose(np.mod(angles, 360.0), 0.0))
        if len(angles) != len(stack) or not len(zero):
            raise ValueError("give one angle per turned view, 0 among them")
        step = 360.0 / len(angles)
        if not np.allclose(np.sort(np.mod(angles, 360.0)), np.arange(len(angles)) * step):
            raise ValueError(
                "the Fourier model scores a view over the whole circle at once; give the turns of a whole "
                "circle, not a part of it (a scan narrower than 360 degrees)"
            )
        return self.evaluate(stack[zero[0]], interval_deg=step, context=context)

    def search(self, views: ArrayLike, *, interval_deg: float = 1.0, chunk: int = 64) -> RotationMatch:
        """No rotation search: the best memory view by amplitudes, then the turn from the phases,
        rounded to the ``interval_deg`` grid (lowest memory index on a tie)."""
        stack = self._views(views)
        step = 360.0 / len(angles_for_interval(interval_deg))
        fam, bearing, index = [], [], []
        for i in range(0, len(stack), chunk):
            spectra = np.fft.rfft(ring_samples(stack[i : i + chunk], self.geometry), axis=-1)
            distance = self._distances(spectra)
            best = distance.argmin(axis=1)
            # correlation of the view turned by s samples with its memory view, over all rings
            cross = (spectra * np.conj(self.spectra[best])).sum(axis=1)
            shift = np.fft.irfft(cross, n=self.azimuths, axis=-1).argmax(axis=1)
            turn = shift * 360.0 / self.azimuths
            fam.append(distance[np.arange(len(best)), best])
            bearing.append((np.rint(turn / step) * step) % 360.0)
            index.append(best)
        if not fam:
            return RotationMatch(np.empty(0), np.empty(0), np.empty(0, np.intp))
        return RotationMatch(np.concatenate(fam), np.concatenate(bearing), np.concatenate(index).astype(np.intp))
