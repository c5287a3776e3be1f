"""The panoramic camera: perspective faces resampled to an equirectangular panorama.

Column 0 of the panorama looks along the heading and azimuth grows clockwise; rows run from
the top of the elevation band down (docs/DESIGN.md). The resampling table depends only on the
camera's settings, so it is built once and every panorama is one ``cv2.remap``.

A band within +-60 degrees of the horizon is covered by four side faces, 90 degrees wide and
tall enough to reach the band's edge at their corners (the cube's up and down faces would
add only slivers there, at the price of two more passes over the whole scene); a wider band
takes all six faces of a cube.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import cv2
import numpy as np

# Cube faces in the agent's frame (forward F, right R, up U), as (looks along, image right,
# image up): front, right, back, left, up, down.
_F, _R, _U = np.eye(3)
FACES = (
    (_F, _R, _U),
    (_R, -_F, _U),
    (-_F, -_R, _U),
    (-_R, _F, _U),
    (_U, _R, -_F),
    (-_U, _R, _F),
)
SIDE_FACES_REACH_DEG = 60.0  # bands within this of the horizon need only the four side faces
# Turned half round, the four side faces are the same faces in another order: front <-> back,
# right <-> left (the up and down faces would also turn in their own plane).
HALF_TURN = (2, 3, 0, 1)


def half_turn(heading_deg):
    """The heading half a turn round, as every pose facing back is computed, so that a pose and
    its half turn are recognised exactly (``is_half_turn``)."""
    return np.mod(np.asarray(heading_deg, np.float64) + 180.0, 360.0)


def is_half_turn(pose, other) -> bool:
    """Whether ``other`` (x, y, z, heading, rig_x, rig_y) stands where ``pose`` does, facing
    exactly back (``half_turn``); rig NaNs compare equal."""
    a, b = np.asarray(pose, np.float64), np.asarray(other, np.float64)
    same = np.array_equal(np.delete(a, 3), np.delete(b, 3), equal_nan=True)
    return bool(same and b[3] == half_turn(a[3]))


# Limits on one panorama, checked before anything is allocated: a cube face beyond GL's usual
# texture limit, a side OpenCV cannot resample (its remap takes under 32,767), or more pixels
# than any sensor here needs (8 MiB a panorama).
MAX_FACE_SIZE = 4096
MAX_PANORAMA_SIDE = 16384
MAX_PANORAMA_PIXELS = 4096 * 2048


@dataclasses.dataclass(frozen=True)
class PanoramaCamera:
    """Cube faces of ``face_size`` pixels, resampled to ``height`` x ``width`` covering
    elevations ``elevation_deg`` (low, high) in degrees."""

    face_size: int = 128
    width: int = 512
    height: int = 128
    elevation_deg: tuple[float, float] = (-45.0, 45.0)

    def __post_init__(self):
        for name in ("face_size", "width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 2:
                raise ValueError(f"{name}={value!r} must be an integer >= 2")
        for name in ("width", "height"):
            if getattr(self, name) > MAX_PANORAMA_SIDE:
                raise ValueError(
                    f"{name}={getattr(self, name)} is above the limit {MAX_PANORAMA_SIDE} "
                    "(sim.render.camera.MAX_PANORAMA_SIDE)"
                )
        if self.face_size > MAX_FACE_SIZE:
            raise ValueError(
                f"face_size={self.face_size} is above the limit {MAX_FACE_SIZE} (sim.render.camera.MAX_FACE_SIZE)"
            )
        if self.width * self.height > MAX_PANORAMA_PIXELS:
            raise ValueError(
                f"width={self.width} x height={self.height} is {self.width * self.height:,} pixels a panorama, above "
                f"the limit {MAX_PANORAMA_PIXELS:,} (sim.render.camera.MAX_PANORAMA_PIXELS)"
            )
        lo, hi = self.elevation_deg
        if not -90.0 <= lo < hi <= 90.0:
            raise ValueError(f"elevation_deg={self.elevation_deg!r} must be (low, high) within -90..90 with low < high")
        object.__setattr__(self, "elevation_deg", (float(lo), float(hi)))

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "elevation_deg": list(self.elevation_deg)}

    @property
    def faces(self) -> tuple:
        """The faces rendered, as (looks along, image right, image up) in the agent's frame."""
        return FACES if max(abs(e) for e in self.elevation_deg) > SIDE_FACES_REACH_DEG else FACES[:4]

    @property
    def face_rows(self) -> int:
        """Each face's height in pixels: ``face_size`` for cube faces; for side faces enough
        rows (and one spare, for bilinear sampling) to reach the band's edge at a corner."""
        if len(self.faces) == 6:
            return self.face_size
        reach = math.tan(math.radians(max(abs(e) for e in self.elevation_deg))) * math.sqrt(2)
        return 2 * math.ceil(self.face_size / 2 * reach + 1)

    @property
    def face_fovy_deg(self) -> float:
        """The faces' vertical field of view (their horizontal one is 90 degrees)."""
        return math.degrees(2 * math.atan(self.face_rows / self.face_size))

    @property
    def reuses_half_turns(self) -> bool:
        """Whether a pose facing back is made from its pair's faces reordered (``HALF_TURN``):
        with the four side faces only."""
        return len(self.faces) == 4

    def face_axes(self, heading_deg: float) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """World-frame (forward, right, up) axes of each face for an agent at ``heading_deg``."""
        h = np.radians(heading_deg)
        basis = np.array([[np.sin(h), np.cos(h), 0.0], [np.cos(h), -np.sin(h), 0.0], [0.0, 0.0, 1.0]])
        return [tuple(axis @ basis for axis in face) for face in self.faces]

    def panorama_from_faces(self, faces_gray: np.ndarray) -> np.ndarray:
        """Resample gray faces (faces, face_rows, face_size) uint8 to the (height, width) panorama."""
        shape = (len(self.faces), self.face_rows, self.face_size)
        if faces_gray.shape != shape:
            raise ValueError(f"faces must be {shape}; got {faces_gray.shape}")
        map_x, map_y = _remap_table(
            self.face_size, self.face_rows, len(self.faces), self.width, self.height, self.elevation_deg
        )
        atlas = faces_gray.reshape(shape[0] * shape[1], shape[2])
        return cv2.remap(atlas, map_x, map_y, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


@functools.lru_cache(maxsize=8)
def _remap_table(size: int, rows: int, n_faces: int, width: int, height: int, elevation: tuple[float, float]):
    lo, hi = elevation
    az = np.radians(np.arange(width) * 360.0 / width)[None, :]
    el = np.radians(hi - (np.arange(height) + 0.5) * (hi - lo) / height)[:, None]
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el) * np.ones_like(az)], axis=-1)
    faces = FACES[:n_faces]
    forward = np.stack([f for f, _, _ in faces])
    face = np.argmax(d @ forward.T, axis=-1)
    f_ax, r_ax, u_ax = (np.stack([faces[k][i] for k in range(n_faces)])[face] for i in range(3))
    depth = np.einsum("hwk,hwk->hw", d, f_ax)
    x = np.einsum("hwk,hwk->hw", d, r_ax) / depth
    y = np.einsum("hwk,hwk->hw", d, u_ax) / depth * (size / rows)  # -1..1 over the face's height
    # Clamp inside the face so bilinear sampling never blends two faces of the atlas.
    col = np.clip((x + 1) / 2 * size - 0.5, 0, size - 1)
    row = np.clip((1 - y) / 2 * rows - 0.5, 0, rows - 1) + face * rows
    return col.astype(np.float32), row.astype(np.float32)
