"""Off-screen renderers of worlds into raw panoramas, behind one small interface.

``make_renderer(world, renderer)`` builds one; each owns its GL context and frees it on
``close()`` or on leaving a ``with`` block. ``mujoco`` is the primary backend; ``pyrender``
(optional extra) renders the world's trimesh scene. Backends are imported only when chosen,
so a missing optional one costs nothing until it is asked for.
"""

from __future__ import annotations

import difflib
import importlib

from sim.render.base import Renderer
from sim.render.camera import PanoramaCamera
from worlds.spec import World

# name -> (module, class): imported on first use.
_BACKENDS = {
    "mujoco": ("sim.render.mujoco_backend", "MujocoRenderer"),
    "pyrender": ("sim.render.pyrender_backend", "PyrenderRenderer"),
}
RENDERERS = tuple(_BACKENDS)

__all__ = ["RENDERERS", "Renderer", "make_renderer"]


def make_renderer(
    world: World, renderer: str = "mujoco", *, camera: PanoramaCamera = PanoramaCamera(), gl: str = "auto"
) -> Renderer:
    """A renderer of ``world``: ``renderer`` is one of RENDERERS."""
    if renderer not in _BACKENDS:
        close = difflib.get_close_matches(str(renderer), RENDERERS, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"renderer={renderer!r} is not a renderer; valid names: {', '.join(RENDERERS)}{hint}")
    module, cls = _BACKENDS[renderer]
    return getattr(importlib.import_module(module), cls)(world, camera, gl=gl)
