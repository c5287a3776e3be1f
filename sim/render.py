"""Off-screen renderers of worlds into raw panoramas, behind one small interface.

``make_renderer(world, backend=...)`` builds one; each owns its GL context and frees it on
``close()`` or on leaving a ``with`` block. ``mujoco`` is the primary backend; ``pyrender``
(optional extra) renders the world's trimesh scene.
"""

from __future__ import annotations

import abc

import cv2
import numpy as np

from sim.camera import PanoramaCamera
from sim.gl import configure_gl
from worlds.mjcf import to_mjcf
from worlds.spec import World

RENDERERS = ("mujoco", "pyrender")
# MuJoCo scales clipping planes by the model extent; fixing the extent makes znear 1 cm.
_EXTENT = 10.0


class Renderer(abc.ABC):
    """Renders the six cube faces at a pose; subclasses give ``_faces_rgb``."""

    name: str
    gl: str

    def __init__(self, world: World, camera: PanoramaCamera):
        self.world, self.camera = world, camera
        self._closed = False

    @abc.abstractmethod
    def _faces_rgb(self, position: np.ndarray, heading_deg: float) -> np.ndarray:
        """(6, S, S, 3) uint8 faces in the camera's face order."""

    def faces(self, x: float, y: float, heading_deg: float, z: float | None = None) -> np.ndarray:
        """The six gray cube faces (6, S, S) at (x, y, z), the camera heading ``heading_deg``."""
        if self._closed:
            raise RuntimeError(f"{self.name} renderer is closed")
        pos = np.array([x, y, self.world.camera_height if z is None else z], float)
        rgb = self._faces_rgb(pos, float(heading_deg))
        s = self.camera.face_size
        return cv2.cvtColor(rgb.reshape(6 * s, s, 3), cv2.COLOR_RGB2GRAY).reshape(6, s, s)

    def panorama(self, x: float, y: float, heading_deg: float, z: float | None = None) -> np.ndarray:
        """The raw equirectangular panorama (height, width) uint8 at a pose."""
        return self.camera.panorama_from_faces(self.faces(x, y, heading_deg, z))

    def close(self) -> None:
        self._closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class MujocoRenderer(Renderer):
    """MuJoCo off-screen rendering of the world's MJCF through OSMesa or EGL."""

    name = "mujoco"

    def __init__(self, world: World, camera: PanoramaCamera = PanoramaCamera(), *, gl: str = "auto"):
        super().__init__(world, camera)
        self.gl = configure_gl(gl)
        try:
            import mujoco
        except ImportError as exc:
            raise ImportError(f"the mujoco renderer needs the 'render' extra: bash scripts/setup.sh render ({exc})") from None

        xml, assets = to_mjcf(world, offscreen_size=camera.face_size)
        xml = xml.replace("  </worldbody>", '    <camera name="panorama" pos="0 0 0" fovy="90"/>\n  </worldbody>')
        xml = xml.replace("  <visual>", f'  <statistic extent="{_EXTENT}" center="0 0 0"/>\n  <visual>')
        xml = xml.replace('<quality shadowsize="0"/>', '<quality shadowsize="0" offsamples="0"/>')
        xml = xml.replace('<map znear="0.01" zfar="200"/>', '<map znear="0.001" zfar="60"/>')
        self._mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(xml, assets)
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        self._cam = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, "panorama")
        self._renderer = mujoco.Renderer(self.model, camera.face_size, camera.face_size)
        self._out = np.empty((6, camera.face_size, camera.face_size, 3), np.uint8)

    def _faces_rgb(self, position, heading_deg):
        for k, (forward, right, up) in enumerate(self.camera.face_axes(heading_deg)):
            # The camera looks along its -z with +y up: columns are its axes in the world.
            self.data.cam_xpos[self._cam] = position
            self.data.cam_xmat[self._cam] = np.column_stack([right, up, -forward]).reshape(-1)
            self._renderer.update_scene(self.data, camera=self._cam)
            self._renderer.render(out=self._out[k])
        return self._out

    def close(self) -> None:
        if not self._closed:
            self._renderer.close()
        super().close()


def make_renderer(world: World, *, backend: str = "mujoco", camera: PanoramaCamera = PanoramaCamera(),
                  gl: str = "auto") -> Renderer:
    """A renderer of ``world``: ``backend`` is one of RENDERERS."""
    if backend == "mujoco":
        return MujocoRenderer(world, camera, gl=gl)
    if backend == "pyrender":
        from sim.pyrender_backend import PyrenderRenderer

        return PyrenderRenderer(world, camera, gl=gl)
    raise ValueError(f"backend={backend!r} is not a renderer; valid names: {', '.join(RENDERERS)}")
