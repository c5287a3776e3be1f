"""The pieces furniture is built of: a primitive ``Part`` in the world, a ``FurnitureType``'s
footprint and builder, the builder that places parts in an object's frame, and the palettes its
colour variation draws from (``worlds.furniture`` holds the types)."""

from __future__ import annotations

import dataclasses
import math
import zlib

import numpy as np

from worlds.spec import Object


@dataclasses.dataclass(frozen=True)
class Part:
    """A box (``size`` = full extents) or a cylinder (``size`` = (diameter, diameter, length),
    its axis along local z), centred at ``center``, turned by compass ``yaw``; coloured by a
    named material or by an RGB colour."""

    name: str
    shape: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    material: str = ""
    rgb: tuple[float, float, float] | None = None
    emission: float = 0.0
    axis: str = "z"  # cylinders: the local axis they run along

    def corners_xy(self) -> np.ndarray:
        """The footprint's four corners (x, y) in the world."""
        hx, hy = self.size[0] / 2, self.size[1] / 2
        if self.shape == "cylinder" and self.axis == "x":
            hx, hy = self.size[2] / 2, self.size[0] / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return local @ _rot(self.yaw).T + np.array(self.center[:2])

    def contains(self, point, margin: float = 0.0) -> bool:
        """Whether a world point lies inside the part (grown by ``margin``)."""
        return bool(self.contains_many(np.asarray(point, float)[None], margin)[0])

    def contains_many(self, points, margin: float = 0.0) -> np.ndarray:
        """For (n, 3) world points, whether each lies inside the part (grown by ``margin``)."""
        d = np.asarray(points, float) - np.asarray(self.center)
        local = d[:, :2] @ _rot(self.yaw)  # world offsets into the part frame
        lx, ly, lz = local[:, 0], local[:, 1], d[:, 2]
        if self.shape == "box":
            return (
                (np.abs(lx) <= self.size[0] / 2 + margin)
                & (np.abs(ly) <= self.size[1] / 2 + margin)
                & (np.abs(lz) <= self.size[2] / 2 + margin)
            )
        r, half = self.size[0] / 2 + margin, self.size[2] / 2 + margin
        if self.axis == "x":
            return (np.abs(lx) <= half) & (np.hypot(ly, lz) <= r)
        return (np.abs(lz) <= half) & (np.hypot(lx, ly) <= r)


def _rot(yaw_deg: float) -> np.ndarray:
    """Object frame to world, for an object whose front (+y) faces compass bearing yaw."""
    f = math.radians(yaw_deg)
    c, s = math.cos(f), math.sin(f)
    if abs(c) < 1e-15:
        c = 0.0
    if abs(s) < 1e-15:
        s = 0.0
    return np.array([[c, s], [-s, c]])


@dataclasses.dataclass(frozen=True)
class FurnitureType:
    size: tuple[float, float, float]
    mount: str  # floor | wall | ceiling
    z: float  # default base height (wall mounts); ceiling mounts hang from the ceiling
    params: dict
    build: object


class _Builder:
    """Collects parts in the object frame."""

    def __init__(self, obj: Object, size, material: str, seed: int):
        self.obj, self.w, self.d, self.h = obj, *size
        self.material = material
        self.parts: list[tuple] = []
        self.rng = np.random.default_rng([seed, zlib.crc32(obj.name.encode())])
        # Without a named material the body takes a seeded neutral colour.
        self.body_rgb = None if material else _colour(self, NEUTRAL_COLOURS)

    def box(self, x0, x1, y0, y1, z0, z1, *, rgb=None, emission=0.0):
        self.parts.append(("box", (x0, x1, y0, y1, z0, z1), self.material, rgb or self.body_rgb, emission, "z"))

    def cylinder(self, x, y, z0, z1, diameter, *, rgb=None, axis="z"):
        self.parts.append(("cylinder", (x, y, z0, z1, diameter), self.material, rgb or self.body_rgb, 0.0, axis))


def _gray(b: _Builder, lo, hi):
    v = float(b.rng.uniform(lo, hi))
    return (v, v, v)


def _colour(b: _Builder, palette):
    c = np.asarray(palette[int(b.rng.integers(len(palette)))], float)
    return tuple(float(x) for x in np.clip(c + b.rng.uniform(-0.06, 0.06, 3), 0, 1))


NEUTRAL_COLOURS = [
    (0.6, 0.6, 0.6),
    (0.45, 0.5, 0.55),
    (0.7, 0.65, 0.55),
    (0.35, 0.35, 0.4),
    (0.55, 0.45, 0.35),
    (0.2, 0.35, 0.5),
    (0.6, 0.25, 0.2),
]
BOOK_COLOURS = [
    (0.55, 0.1, 0.1),
    (0.1, 0.2, 0.5),
    (0.15, 0.4, 0.2),
    (0.8, 0.7, 0.3),
    (0.9, 0.9, 0.85),
    (0.2, 0.2, 0.2),
    (0.6, 0.35, 0.15),
    (0.4, 0.1, 0.4),
    (0.85, 0.45, 0.1),
    (0.3, 0.6, 0.7),
]
SIGN_COLOURS = [(0.1, 0.45, 0.2), (0.1, 0.2, 0.55), (0.7, 0.1, 0.1), (0.2, 0.2, 0.2), (0.85, 0.7, 0.1)]
CABLE_COLOURS = [(0.1, 0.1, 0.1), (0.8, 0.8, 0.8), (0.2, 0.3, 0.7), (0.8, 0.6, 0.1), (0.3, 0.5, 0.3)]
PAPER_COLOURS = [(0.95, 0.95, 0.92), (0.95, 0.9, 0.5), (0.6, 0.8, 0.95), (0.95, 0.7, 0.7), (0.7, 0.9, 0.7)]
