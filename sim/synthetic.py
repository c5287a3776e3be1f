"""An analytic box room ray-cast in numpy: raw panoramas with no renderer at all.

Walls carry panels of seeded random gray and height, so views change with position through
real parallax. It serves the core demonstration and tests that need a known geometry.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from scenefam.lattice import Lattice


@dataclasses.dataclass(frozen=True)
class BoxRoom:
    """A room [0, width] x [0, depth] (x east, y north) of ``height`` metres with panelled walls."""

    width: float = 7.3
    depth: float = 6.9
    height: float = 2.8
    seed: int = 0
    panel_min: float = 0.15
    panel_max: float = 0.9

    def __post_init__(self):
        for name in ("width", "depth", "height", "panel_min", "panel_max"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be a positive length in metres")
        rng = np.random.default_rng(self.seed)
        perimeter = 2 * (self.width + self.depth)
        edges = [0.0]
        while edges[-1] < perimeter:
            edges.append(edges[-1] + rng.uniform(self.panel_min, self.panel_max))
        n = len(edges) - 1
        object.__setattr__(self, "_edges", np.asarray(edges))
        object.__setattr__(self, "_gray", rng.integers(20, 236, n).astype(np.float64))
        object.__setattr__(self, "_top", rng.uniform(0.3, self.height, n))
        object.__setattr__(self, "_bottom", rng.uniform(0.0, 0.8, n))

    def panorama(
        self,
        x: float,
        y: float,
        *,
        camera_height: float = 1.28,
        heading_deg: float = 0.0,
        shape: tuple[int, int] = (48, 192),
        elevation_deg: tuple[float, float] = (-40.0, 60.0),
    ) -> np.ndarray:
        """The raw equirectangular panorama (uint8, ``shape`` rows x columns) seen from (x, y)."""
        if not (0 < x < self.width and 0 < y < self.depth):
            raise ValueError(f"camera ({x}, {y}) is outside the room [0, {self.width}] x [0, {self.depth}]")
        rows, cols = shape
        azimuth = np.radians(heading_deg + np.arange(cols) * 360.0 / cols)
        lo, hi = elevation_deg
        elevation = np.radians(hi - (np.arange(rows) + 0.5) * (hi - lo) / rows)
        dx, dy = np.sin(azimuth), np.cos(azimuth)
        with np.errstate(divide="ignore"):
            tx = np.where(dx > 0, (self.width - x) / dx, np.where(dx < 0, -x / dx, np.inf))
            ty = np.where(dy > 0, (self.depth - y) / dy, np.where(dy < 0, -y / dy, np.inf))
        t = np.minimum(tx, ty)
        hx, hy = x + t * dx, y + t * dy
        # Perimeter coordinate, anticlockwise from the south-west corner.
        w, d = self.width, self.depth
        u = np.where(ty <= tx, np.where(dy < 0, hx, w + d + (w - hx)), np.where(dx > 0, w + hy, 2 * w + d + (d - hy)))
        panel = np.clip(np.searchsorted(self._edges, u, side="right") - 1, 0, self._gray.size - 1)
        z = camera_height + t[None, :] * np.tan(elevation)[:, None]
        on_panel = (z >= self._bottom[panel][None, :]) & (z <= self._top[panel][None, :])
        wall = np.where(on_panel, self._gray[panel][None, :], 128.0)
        value = np.where(z > self.height, 230.0, np.where(z < 0, 60.0, wall))
        return value.astype(np.uint8)

    def survey(self, lattice: Lattice, **kwargs) -> np.ndarray:
        """Panoramas at every lattice node, heading north: (n, rows, cols) uint8."""
        return np.stack([self.panorama(float(px), float(py), **kwargs) for px, py in lattice.xy])
