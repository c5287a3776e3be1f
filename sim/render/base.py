"""The renderer interface every renderer implements: cube faces at a pose, the panorama made
from them, and ``close()`` / a ``with`` block for the GL context it owns."""

from __future__ import annotations

import abc

import cv2
import numpy as np

from sim.render.camera import PanoramaCamera
from worlds.spec import World


class Renderer(abc.ABC):
    """Renders the six cube faces at a pose; subclasses give ``_faces_rgb``."""

    name: str
    gl: str

    def __init__(self, world: World, camera: PanoramaCamera):
        self.world, self.camera = world, camera
        self._closed = False

    @abc.abstractmethod
    def _faces_rgb(self, position: np.ndarray, heading_deg: float, rig: np.ndarray | None) -> np.ndarray:
        """(faces, rows, S, 3) uint8 faces in the camera's face order; ``rig`` as in ``faces``."""

    def faces(
        self, x: float, y: float, heading_deg: float, z: float | None = None, *, rig: tuple[float, float] | None = None
    ) -> np.ndarray:
        """The gray faces (faces, rows, S) at (x, y, z), the camera heading ``heading_deg``.
        ``rig``: where the survey rig's track is centred, (x, y) (``worlds.rig.survey_rig_origins``),
        its flatcar under the camera; ``None``: no rig in view."""
        if self._closed:
            raise RuntimeError(f"{self.name} renderer is closed")
        pos = np.array([x, y, self.world.camera_height if z is None else z], float)
        if rig is not None:
            # The rig carries the camera: at another height it stands that much taller or lower.
            rig = np.array([rig[0], rig[1], pos[2] - self.world.camera_height], float)
            if not np.isfinite(rig).all():
                raise ValueError(f"rig={tuple(rig[:2])!r} must be a finite (x, y), or None for no rig")
        rgb = self._faces_rgb(pos, float(heading_deg), rig)
        n, rows, s = len(self.camera.faces), self.camera.face_rows, self.camera.face_size
        if self.world.gray == "green":
            return np.ascontiguousarray(rgb[..., 1])
        return cv2.cvtColor(rgb.reshape(n * rows, s, 3), cv2.COLOR_RGB2GRAY).reshape(n, rows, s)

    def panorama(
        self, x: float, y: float, heading_deg: float, z: float | None = None, *, rig: tuple[float, float] | None = None
    ) -> np.ndarray:
        """The raw equirectangular panorama (height, width) uint8 at a pose (``rig`` as in ``faces``)."""
        return self.camera.panorama_from_faces(self.faces(x, y, heading_deg, z, rig=rig))

    def close(self) -> None:
        self._closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
