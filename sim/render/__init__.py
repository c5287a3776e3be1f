"""Off-screen renderers of worlds into raw panoramas, behind one small interface.

``make_renderer(world, renderer)`` builds one; each owns its GL context and frees it on
``close()`` or on leaving a ``with`` block. ``mujoco`` is the primary renderer; ``pyrender``
(optional extra) renders the world's trimesh scene. Renderers are imported only when chosen,
so a missing optional one costs nothing until it is asked for.
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib

from sim.render.base import Renderer
from sim.render.camera import PanoramaCamera
from worlds.spec import World

# name -> (module, class): imported on first use.
_BACKENDS = {
    "mujoco": ("sim.render.mujoco_renderer", "MujocoRenderer"),
    "pyrender": ("sim.render.pyrender_renderer", "PyrenderRenderer"),
}
RENDERERS = tuple(_BACKENDS)

__all__ = ["RENDERERS", "RenderOptions", "Renderer", "check_renderer", "make_renderer"]


@dataclasses.dataclass(frozen=True)
class RenderOptions:
    """How an experiment renders what it needs: the ``camera`` (``None``: the experiment's
    default, the survey's own camera where it matches frames to the survey), the ``gl`` platform
    (``auto``, ``osmesa``, ``egl``), the ``renderer`` and the render ``workers`` (``None``: the
    cores). Frozen, so one value travels through ``reproduce`` and every experiment."""

    camera: PanoramaCamera | None = None
    gl: str = "auto"
    renderer: str = "mujoco"
    workers: int | None = None

    def __post_init__(self) -> None:
        from sim.render.gl import check_gl

        check_gl(self.gl)
        check_renderer(self.renderer)
        if self.workers is not None and (
            isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1
        ):
            raise ValueError(f"workers={self.workers!r} must be a whole number >= 1, or None for the cores")

    def survey_options(self, default_camera: PanoramaCamera) -> dict:
        """Keyword arguments for ``sim.render.survey.survey`` and ``render_trajectory``: an
        experiment waits for another writing the same cached file, then reuses it."""
        return {
            "camera": self.camera or default_camera,
            "gl": self.gl,
            "renderer": self.renderer,
            "workers": self.workers,
            "wait_for_writer": True,
        }

    def to_dict(self) -> dict:
        """What a result records of how it was rendered."""
        return {
            "camera": None if self.camera is None else self.camera.to_dict(),
            "gl": self.gl,
            "renderer": self.renderer,
            "workers": self.workers,
        }


def check_renderer(renderer: str) -> str:
    """``renderer`` if it is one of RENDERERS, else ValueError naming the valid ones."""
    if renderer not in _BACKENDS:
        close = difflib.get_close_matches(str(renderer), RENDERERS, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"renderer={renderer!r} is not a renderer; valid names: {', '.join(RENDERERS)}{hint}")
    return renderer


def make_renderer(
    world: World, renderer: str = "mujoco", *, camera: PanoramaCamera = PanoramaCamera(), gl: str = "auto"
) -> Renderer:
    """A renderer of ``world``: ``renderer`` is one of RENDERERS."""
    module, cls = _BACKENDS[check_renderer(renderer)]
    return getattr(importlib.import_module(module), cls)(world, camera, gl=gl)
