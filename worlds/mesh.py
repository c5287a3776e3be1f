"""World to a ``trimesh.Scene`` (for pyrender and geometric queries), and line-of-sight tests."""

from __future__ import annotations

import numpy as np

from worlds.furniture import Part
from worlds.model import world_parts
from worlds.spec import World


def _transform(part: Part) -> np.ndarray:
    f = np.radians(part.yaw)
    c, s = np.cos(f), np.sin(f)
    m = np.eye(4)
    m[:2, :2] = [[c, s], [-s, c]]  # compass yaw: a clockwise turn seen from above
    if part.shape == "cylinder" and part.axis == "x":
        lay = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float)  # local z onto x
        m[:3, :3] = m[:3, :3] @ lay
    m[:3, 3] = part.center
    return m


def part_mesh(part: Part, colour):
    import trimesh

    if part.shape == "box":
        mesh = trimesh.creation.box(extents=part.size, transform=_transform(part))
    else:
        mesh = trimesh.creation.cylinder(
            radius=part.size[0] / 2, height=part.size[2], sections=16, transform=_transform(part)
        )
    rgba = np.append(np.rint(np.asarray(colour) * 255), 255).astype(np.uint8)
    mesh.visual.face_colors = np.tile(rgba, (len(mesh.faces), 1))
    return mesh


def to_trimesh(world: World):
    """A ``trimesh.Scene`` with one coloured mesh per part (its material's base colour)."""
    import trimesh

    scene = trimesh.Scene()
    for part in world_parts(world):
        colour = part.rgb if part.rgb is not None else world.material(part.material).color
        scene.add_geometry(part_mesh(part, colour), geom_name=part.name)
    return scene


class Occluders:
    """All of a world's triangles, for segment tests (Moller-Trumbore, vectorised in numpy)."""

    def __init__(self, world: World):
        import trimesh

        meshes = [part_mesh(p, (0.5, 0.5, 0.5)) for p in world_parts(world)]
        tris = trimesh.util.concatenate(meshes).triangles
        self.v0 = tris[:, 0]
        self.e1 = tris[:, 1] - tris[:, 0]
        self.e2 = tris[:, 2] - tris[:, 0]

    def visible(self, a, b, *, eps: float = 1e-6) -> bool:
        """Whether the segment from point ``a`` to point ``b`` crosses no surface."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        d = b - a
        p = np.cross(d, self.e2)
        det = np.einsum("ij,ij->i", self.e1, p)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = a - self.v0
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, self.e1)
        v = (q @ d) * inv
        t = np.einsum("ij,ij->i", self.e2, q) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > eps) & (t < 1 - eps)
        return not bool(hit.any())
