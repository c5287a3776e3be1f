"""The lamps computed once: each vertex's direct light from every spot lamp, as fixed-function GL
computes it, written into its normal so that one directional light draws the same colours.

Fixed-function GL lights each vertex by ``emission + sum_i att_i * spot_i * max(n . l_i, 0) *
diffuse_i``, clamps it and interpolates it across the triangle. Where every lamp has one colour
``c`` (its diffuse ``D_i * c``), the lamps' sum is ``s * c``, a scalar ``s`` a vertex. A unit normal
whose z is ``s / k``, lit by one directional light shining down with diffuse ``k * c``, gives
``s * c`` again: the clamp and the interpolation are GL's own, as before. A survey's lamps and
scenery are fixed, so ``s`` is computed once, when the renderer is built; only the survey rig
moves, and its few vertices are lit again at each pose. Per vertex GL then evaluates one
directional light instead of eight spot lights (``benchmarks/bench_survey.py``).
"""

from __future__ import annotations

import numpy as np

# Why a model keeps its lamps: each reason is a term the one directional light cannot carry.
_SPOT, _DIRECTIONAL = 0, 1


def why_not_bakeable(model) -> str | None:
    """None where ``model``'s lamps can be baked; else why not, in words."""
    if model.nlight == 0:
        return "it has no lamps"
    active = model.light_active.astype(bool)
    if not active.any():
        return "no lamp is on"
    if model.light_castshadow[active].any():
        return "a lamp casts shadows"
    if np.abs(model.light_ambient[active]).max() > 0 or np.abs(model.light_specular[active]).max() > 0:
        return "a lamp has an ambient or specular term"
    if (model.light_type[active] != _SPOT).any():
        return "a lamp is not a spot or point light"
    if (model.light_attenuation[active][:, 0] <= 0).any() or (model.light_attenuation[active] < 0).any():
        return "a lamp's light has no bound near it (its constant attenuation is not positive)"
    if model.nmat and (np.abs(model.mat_specular).max() > 0 or np.abs(model.mat_reflectance).max() > 0):
        return "a material is specular or reflective"
    if (model.geom_type != 7).any():  # mjGEOM_MESH: a primitive's normals are MuJoCo's own
        return "a geom is not a mesh"
    if len(np.unique(model.geom_dataid)) < model.ngeom:
        return "two geoms share a mesh"
    diffuse = model.light_diffuse[active]
    colour = diffuse / np.maximum(diffuse.max(axis=1, keepdims=True), 1e-12)
    if np.abs(colour - colour[0]).max() > 1e-6:
        return "the lamps differ in colour"
    return None


class BakedLight:
    """The lamps of ``model`` (an ``mujoco.MjModel`` after ``mj_forward``) baked into its mesh
    normals, in place, leaving one directional light on. ``relight(data, geoms)`` lights the
    meshes of moved geoms again."""

    def __init__(self, model, data):
        reason = why_not_bakeable(model)
        if reason is not None:
            raise ValueError(f"the lamps cannot be baked: {reason}")
        active = np.flatnonzero(model.light_active)
        # The lamps in the world frame, as mj_forward placed them (they are fixed to the world).
        self._pos = data.light_xpos[active].copy()
        self._dir = data.light_xdir[active].copy()
        self._dir /= np.linalg.norm(self._dir, axis=1, keepdims=True)
        self._att = model.light_attenuation[active].copy()
        self._cos_cut = np.cos(np.radians(model.light_cutoff[active]))
        self._cut_off = model.light_cutoff[active] < 180.0
        self._exponent = model.light_exponent[active].copy()
        diffuse = model.light_diffuse[active]
        self._strength = diffuse.max(axis=1)
        colour = diffuse[0] / self._strength[0]
        self._model = model
        self._true_normals = model.mesh_normal.copy()
        # The directional light's strength: no vertex, the moving rig's included, can receive more
        # than every lamp facing it from the nearest (attenuation at most 1 / its constant term).
        self.scale = max(float((self._strength / self._att[:, 0]).sum()), 1e-9)
        for g in range(model.ngeom):
            points, normals, index = self._corners(data, g)
            self._write(data, g, self._direct(points, normals), index)
        self._moving: dict[int, tuple] = {}  # geom -> its corners where it was built, normals, index
        model.light_active[:] = 0
        first = active[0]
        model.light_active[first] = 1
        model.light_type[first] = _DIRECTIONAL
        model.light_dir[first] = (0.0, 0.0, -1.0)
        model.light_dir0[first] = (0.0, 0.0, -1.0)
        model.light_attenuation[first] = (1.0, 0.0, 0.0)
        model.light_cutoff[first] = 180.0
        model.light_exponent[first] = 0.0
        model.light_diffuse[first] = self.scale * colour

    def _corners(self, data, geom: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World-frame corner positions and true normals of a mesh geom, and the normal indices."""
        m = self._model
        mesh = m.geom_dataid[geom]
        fa, fn = m.mesh_faceadr[mesh], m.mesh_facenum[mesh]
        verts = m.mesh_vert[m.mesh_vertadr[mesh] + m.mesh_face[fa : fa + fn].reshape(-1)]
        index = m.mesh_normaladr[mesh] + m.mesh_facenormal[fa : fa + fn].reshape(-1)
        rot = data.geom_xmat[geom].reshape(3, 3)
        return verts @ rot.T + data.geom_xpos[geom], self._true_normals[index] @ rot.T, index

    def _direct(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """Each corner's ``s``: the lamps' direct light in units of the common colour."""
        to_lamp = self._pos[None, :, :] - points[:, None, :]  # (corners, lamps, 3)
        d = np.linalg.norm(to_lamp, axis=2)
        unit = to_lamp / np.maximum(d, 1e-12)[:, :, None]
        a0, a1, a2 = self._att.T
        att = 1.0 / (a0 + a1 * d + a2 * d * d)
        cos = -np.einsum("clk,lk->cl", unit, self._dir)
        spot = np.where(cos >= self._cos_cut, np.maximum(cos, 0.0) ** self._exponent, 0.0)
        spot = np.where(self._cut_off, spot, 1.0)
        facing = np.maximum(np.einsum("clk,ck->cl", unit, normals), 0.0)
        return (self._strength * att * spot * facing).sum(axis=1)

    def _write(self, data, geom: int, s: np.ndarray, index: np.ndarray) -> None:
        t = np.clip(s / self.scale, 0.0, 1.0)
        world = np.column_stack([np.sqrt(1.0 - t * t), np.zeros_like(t), t])
        self._model.mesh_normal[index] = (world @ data.geom_xmat[geom].reshape(3, 3)).astype(np.float32)

    def relight(self, data, geoms) -> list[int]:
        """Light the meshes of ``geoms`` again where ``data.geom_xpos`` now puts them (moved, not
        turned); the meshes to upload again."""
        meshes = []
        for g in map(int, geoms):
            if g not in self._moving:
                self._moving[g] = (*self._corners(data, g), data.geom_xpos[g].copy())
            points, normals, index, built_at = self._moving[g]
            self._write(data, g, self._direct(points + (data.geom_xpos[g] - built_at), normals), index)
            meshes.append(int(self._model.geom_dataid[g]))
        return meshes
