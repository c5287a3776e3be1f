"""The pyrender renderer: renders the world's trimesh scene (an optional extra).

pyrender 0.1.45 pins PyOpenGL 3.1.0, which breaks MuJoCo's EGL path and pyrender's own
OSMesa path; install it with ``scripts/setup.sh pyrender``, which keeps PyOpenGL 3.1.10 and
adds pyrender without its pin. Its shader cache keys programs by
``OpenGL.contextdata.getContext()``, which under OSMesa is a new pointer object on every call,
so the cache never hits and every frame recompiles its shaders; a renderer here owns exactly
one context, so it keys programs by shader names and defines alone. Under EGL, pyrender's
clean-up terminates the EGL display, which is the one MuJoCo's renderers in the same process
share; here closing destroys only pyrender's own context.

The world's parts are merged into one mesh (one draw call); pyrender's point lights fall off
with distance where MuJoCo's here do not, so the two renderers agree in geometry, not pixels.
"""

from __future__ import annotations

import os

import numpy as np

from sim.render.base import Renderer
from sim.render.camera import PanoramaCamera
from sim.render.gl import configure_gl
from worlds.lighting import ambient_level
from worlds.spec import World

# pyrender's lights are in candela with inverse-square fall-off: this scale puts a light
# two metres away at about the brightness MuJoCo gives it.
_LIGHT_SCALE = 8.0


def _import_pyrender():
    try:
        import pyrender
    except ImportError as exc:
        raise ImportError(
            "the pyrender renderer needs the 'pyrender' extra: run `bash scripts/setup.sh pyrender` "
            f"(pyrender 0.1.45 without its PyOpenGL pin) ({exc})"
        ) from None
    return pyrender


def _stable_cache(pyrender):
    base = pyrender.shader_program.ShaderProgramCache

    class ContextStableShaderCache(base):
        """ShaderProgramCache keyed without the context: one cache serves one context."""

        def get_program(self, vertex_shader, fragment_shader, geometry_shader=None, defines=None):
            defines = defines or {}
            files = (vertex_shader, fragment_shader, geometry_shader)
            key = (tuple(os.path.basename(f) for f in files if f), tuple(sorted(defines.items())))
            program = self._program_cache.get(key)
            if program is None:
                vs, fs, gs = (os.path.join(self.shader_dir, f) if f else None for f in files)
                program = pyrender.shader_program.ShaderProgram(
                    vertex_shader=vs, fragment_shader=fs, geometry_shader=gs, defines=defines
                )
                self._program_cache[key] = program
            return program

    return ContextStableShaderCache()


def _destroy_egl_context_only(platform) -> None:
    from OpenGL.EGL import eglDestroyContext

    if platform._egl_display is not None and platform._egl_context is not None:
        eglDestroyContext(platform._egl_display, platform._egl_context)
    platform._egl_context = None
    platform._egl_display = None  # left initialised: it is shared with MuJoCo


class PyrenderRenderer(Renderer):
    name = "pyrender"

    def __init__(self, world: World, camera: PanoramaCamera = PanoramaCamera(), *, gl: str = "auto"):
        super().__init__(world, camera)
        self.gl = configure_gl(gl)
        pyrender = _import_pyrender()
        import trimesh

        from worlds.mesh import part_mesh, to_trimesh
        from worlds.rig import rig_parts

        merged = trimesh.util.concatenate(list(to_trimesh(world).geometry.values()))
        sky = list(world.sky_color) + [1.0] if any(s.outdoor for s in world.spaces) else [0, 0, 0, 1]
        self.scene = pyrender.Scene(ambient_light=[ambient_level(world)] * 3, bg_color=sky)
        self.scene.add(pyrender.Mesh.from_trimesh(merged, smooth=False))
        # The survey rig: the track's node goes to each pose's rig, the car's under the camera.
        track, car = rig_parts(world)
        self._rig_nodes = [
            self.scene.add(
                pyrender.Mesh.from_trimesh(trimesh.util.concatenate([part_mesh(p, p.rgb) for p in parts]), smooth=False)
            )
            for parts in ((track, car) if track else ())
        ]
        for light in world.lights:
            pose = np.eye(4)  # a pyrender spot shines along its -z: straight down
            pose[:3, 3] = light.position
            power = {"color": light.color, "intensity": light.intensity * _LIGHT_SCALE}
            lamp = (
                pyrender.SpotLight(**power, innerConeAngle=0.0, outerConeAngle=np.pi / 2)
                if light.beam == "down"
                else pyrender.PointLight(**power)
            )
            self.scene.add(lamp, pose=pose)
        self._camera_node = self.scene.add(
            pyrender.PerspectiveCamera(
                yfov=np.radians(camera.face_fovy_deg),
                aspectRatio=camera.face_size / camera.face_rows,
                znear=0.01,
                zfar=200.0,
            )
        )
        self._renderer = pyrender.OffscreenRenderer(camera.face_size, camera.face_rows)
        self._renderer._renderer._program_cache = _stable_cache(pyrender)
        platform = self._renderer._platform
        if hasattr(platform, "_egl_display"):
            platform.delete_context = lambda: _destroy_egl_context_only(platform)
        self._out = np.empty((len(camera.faces), camera.face_rows, camera.face_size, 3), np.uint8)

    def _faces_rgb(self, position, heading_deg, rig):
        for node, origin in zip(self._rig_nodes, (rig, (position[0], position[1], 0.0 if rig is None else rig[2]))):
            node.mesh.is_visible = rig is not None
            if rig is not None:
                pose = np.eye(4)
                pose[:3, 3] = origin
                self.scene.set_pose(node, pose)
        for k, (forward, right, up) in enumerate(self.camera.face_axes(heading_deg)):
            pose = np.eye(4)
            pose[:3, :3] = np.column_stack([right, up, -forward])
            pose[:3, 3] = position
            self.scene.set_pose(self._camera_node, pose)
            colour, _ = self._renderer.render(self.scene)
            self._out[k] = colour[..., :3]
        return self._out

    def close(self) -> None:
        if not self._closed:
            self._renderer.delete()
        super().close()
