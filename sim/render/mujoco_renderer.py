"""MuJoCo's classic off-screen renderer (OSMesa or EGL) of a world's MJCF: the primary renderer."""

from __future__ import annotations

import logging

import numpy as np

from sim.render.baked_light import BakedLight, why_not_bakeable
from sim.render.base import Renderer
from sim.render.camera import PanoramaCamera
from sim.render.gl import configure_gl
from worlds.mjcf import CAMERA, PALETTE_TEXTURES, RIG_FRAMES, to_mjcf
from worlds.spec import World

log = logging.getLogger(__name__)

# How the lamps are drawn: "baked" into the mesh normals once (sim.render.baked_light), by GL as
# "lamps" at every vertex of every frame, or "auto": baked wherever the model allows.
LIGHTS = ("auto", "baked", "lamps")
_HIDDEN_GROUP = 5  # a geom group MuJoCo's default visual options do not draw


class MujocoRenderer(Renderer):
    """MuJoCo off-screen rendering of the world's MJCF through OSMesa or EGL.

    ``merge`` and ``cull``: the merged scene, each face drawing only the geoms in its view
    (``False``: one geom per part, every geom on every face). ``light``: one of ``LIGHTS``.
    ``nearest_palettes``: sample the palette textures nearest. ``False`` for either of the last
    two gives the formulation before each was made, for the benchmark and the tests."""

    name = "mujoco"

    def __init__(
        self,
        world: World,
        camera: PanoramaCamera = PanoramaCamera(),
        *,
        gl: str = "auto",
        merge: bool = True,
        cull: bool = True,
        light: str = "auto",
        nearest_palettes: bool = True,
    ):
        super().__init__(world, camera)
        if light not in LIGHTS:
            raise ValueError(f"light={light!r} is not a way to light the scene; valid names: {', '.join(LIGHTS)}")
        self.cull = cull
        self.gl = configure_gl(gl)
        try:
            import mujoco
        except ImportError as exc:
            raise ImportError(
                f"the mujoco renderer needs the 'render' extra: bash scripts/setup.sh render ({exc})"
            ) from None

        n_faces, size, rows = len(camera.faces), camera.face_size, camera.face_rows
        # The faces are drawn side by side into one buffer and read back together.
        xml, assets = to_mjcf(world, buffer_size=(n_faces * size, rows), fovy_deg=camera.face_fovy_deg, merge=merge)
        self._mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(xml, assets)
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        reason = why_not_bakeable(self.model)
        if light == "baked" and reason is not None:
            raise ValueError(f"light='baked': the lamps of {world.name} cannot be baked: {reason}")
        self._baked = None
        if light != "lamps" and reason is None:
            self._baked = BakedLight(self.model, self.data)
            mujoco.mj_forward(self.model, self.data)
        elif light == "auto" and world.lights:
            log.info("%s: lamps drawn by GL (they cannot be baked: %s)", world.name, reason)
        self.light = "lamps" if self._baked is None else "baked"
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA)
        # Our own loop over MuJoCo's C API rather than mujoco.Renderer, which per image makes
        # its context current, copies the scene flags, waits for the rasteriser and flips the
        # image: here once per panorama.
        from mujoco import gl_context

        self._gl = gl_context.GLContext(n_faces * size, rows)
        self._gl.make_current()
        self._context = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_50)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        if nearest_palettes:
            self._nearest_palettes()
        self._scene = mujoco.MjvScene(self.model, maxgeom=max(1000, 2 * self.model.ngeom))
        self._option = mujoco.MjvOption()
        self._rects = [mujoco.MjrRect(k * size, 0, size, rows) for k in range(n_faces)]
        self._buffer_rect = mujoco.MjrRect(0, 0, n_faces * size, rows)
        # World-frame bounding boxes of the geoms (static but for the rig's), for culling each face's view.
        rot = self.data.geom_xmat.reshape(-1, 3, 3)
        local_centre, local_half = self.model.geom_aabb[:, :3], self.model.geom_aabb[:, 3:]
        self._centre = self.data.geom_xpos + np.einsum("gij,gj->gi", rot, local_centre)
        self._half = np.einsum("gij,gj->gi", np.abs(rot), local_half)
        # The rig's geoms are moved to each pose's rig: their places at the origin are kept.
        names = [self.model.geom(i).name for i in range(self.model.ngeom)]
        self._rig = [np.array([i for i, n in enumerate(names) if n.startswith(f"rig_{f}_")], int) for f in RIG_FRAMES]
        self._rig_home = [(self.data.geom_xpos[ids].copy(), self._centre[ids].copy()) for ids in self._rig]
        self._rig_at: list[tuple | None] = [None] * len(self._rig)  # where each rig frame was last put
        self._with_rig = np.ones(self.model.ngeom, bool)
        self._without_rig = self._with_rig.copy()
        for ids in self._rig:
            self._without_rig[ids] = False
        self._tangents = (1.0, rows / size)
        self._buffer = np.empty((rows, n_faces * size, 3), np.uint8)

    def _nearest_palettes(self) -> None:
        """Sample the palette textures nearest: each triangle reads one texel's centre, so the
        pixels are the same, and the rasteriser skips the mipmap lookups."""
        from OpenGL import GL

        for i in range(self.model.ntex):
            if self.model.tex(i).name in PALETTE_TEXTURES:
                GL.glBindTexture(GL.GL_TEXTURE_2D, int(self._context.texture[i]))
                GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST)
                GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST)
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)

    def _faces_rgb(self, position, heading_deg, rig):
        mujoco = self._mujoco
        self._gl.make_current()
        cam = self._cam.fixedcamid
        if rig is None:
            shown = self._without_rig
        else:  # the track frame goes to the pose's rig, the car frame under the camera
            shown = self._with_rig
            for k, (ids, (xpos, centre), origin) in enumerate(
                zip(self._rig, self._rig_home, (rig, (position[0], position[1], rig[2])))
            ):
                origin = tuple(origin)
                if origin == self._rig_at[k]:
                    continue  # the track stays put along a transect: its light is still right
                self._rig_at[k] = origin
                self.data.geom_xpos[ids] = xpos + origin
                self._centre[ids] = centre + origin
                if self._baked is not None:
                    for mesh in self._baked.relight(self.data, ids):
                        mujoco.mjr_uploadMesh(self.model, self._context, mesh)
        if not self.cull:
            self.model.geom_group[:] = np.where(shown, 0, _HIDDEN_GROUP)
        for k, (forward, right, up) in enumerate(self.camera.face_axes(heading_deg)):
            if self.cull:
                # Geoms outside the face's view go to a group the scene leaves out.
                in_view = shown & self._in_view(position, forward, right, up)
                self.model.geom_group[:] = np.where(in_view, 0, _HIDDEN_GROUP)
            # The camera looks along its -z with +y up: columns are its axes in the world.
            self.data.cam_xpos[cam] = position
            self.data.cam_xmat[cam] = np.column_stack([right, up, -forward]).reshape(-1)
            mujoco.mjv_updateScene(
                self.model, self.data, self._option, None, self._cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene
            )
            mujoco.mjr_render(self._rects[k], self._scene, self._context)
        mujoco.mjr_readPixels(self._buffer, None, self._buffer_rect, self._context)
        n, s = len(self.camera.faces), self.camera.face_size
        # Faces side by side, rows bottom-up as OpenGL reads them: to (faces, rows, S, 3) top-down.
        return self._buffer[::-1].reshape(self._buffer.shape[0], n, s, 3).transpose(1, 0, 2, 3)

    def _in_view(self, position, forward, right, up) -> np.ndarray:
        """Whether each geom's bounding box reaches into the face's view (conservatively: a box
        is left out only when it lies wholly outside one of the four side planes)."""
        tx, ty = self._tangents
        normals = np.stack([tx * forward - right, tx * forward + right, ty * forward - up, ty * forward + up])
        reach = (self._centre - position) @ normals.T + self._half @ np.abs(normals).T
        return (reach >= 0).all(axis=1)

    def close(self) -> None:
        if not self._closed:
            with self._gl.as_current():
                self._context.free()
            self._gl.free()
        super().close()
