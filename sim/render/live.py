"""The live counterpart of a survey file: views rendered on demand at any continuous pose."""

from __future__ import annotations

import numpy as np

import scenefam
from sim.render import make_renderer
from sim.render.camera import PanoramaCamera
from worlds.spec import World


class LiveWorld:
    """A world rendered on demand: ``panorama(x, y, heading)`` and the sensor ``view`` there.

    It owns a renderer (and so a GL context): ``close()`` it, or use it in a ``with`` block.
    """

    def __init__(
        self, world: World, *, camera: PanoramaCamera = PanoramaCamera(), renderer: str = "mujoco", gl: str = "auto"
    ):
        self.world, self.camera = world, camera
        self.renderer = make_renderer(world, renderer, camera=camera, gl=gl)

    def panorama(self, x: float, y: float, heading_deg: float) -> np.ndarray:
        return self.renderer.panorama(x, y, heading_deg)

    def view(self, x: float, y: float, heading_deg: float, config: scenefam.SensorConfig) -> np.ndarray:
        """The N x N view a sensor with ``config`` has at (x, y) facing ``heading_deg``."""
        return scenefam.view_from_panorama(
            self.panorama(x, y, heading_deg), config, elevation_deg=self.camera.elevation_deg
        )

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
