"""World to a ``trimesh.Scene`` (for pyrender and geometric queries), line-of-sight tests, and
which points lie inside a mesh's closed bodies."""

from __future__ import annotations

import functools

import numpy as np

from worlds.model import mesh_soups, mesh_soups_of, world_parts
from worlds.parts import Part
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
    for mesh, soups in mesh_soups(world):
        for k, soup in enumerate(soups):
            scene.add_geometry(soup_mesh(soup), geom_name=f"{mesh.name}/{k}")
    return scene


def soup_mesh(soup):
    """A soup as a trimesh with a colour per face, in both windings (the files mix them); a
    texture is drawn as its mean colour (pyrender is the second renderer; MuJoCo draws it)."""
    import trimesh

    tris = np.concatenate([soup.triangles, soup.triangles[:, ::-1]])
    colours = soup.colours if soup.texture is None else soup.colours * soup.texture.reshape(-1, 3).mean(0) / 255
    mesh = trimesh.Trimesh(tris.reshape(-1, 3), np.arange(3 * len(tris)).reshape(-1, 3), process=False)
    rgba = np.column_stack([np.round(np.concatenate([colours, colours]) * 255), np.full(len(tris), 255)])
    mesh.visual.face_colors = rgba.astype(np.uint8)
    return mesh


@functools.lru_cache(maxsize=16)
def _closed_bodies(meshes) -> list[np.ndarray]:
    """The triangles (n, 3, 3) of each watertight body of the world's meshes: the only mesh
    geometry a point can be inside (a blade of grass or a scanned wall has no inside)."""
    import trimesh

    bodies = []
    for mesh in meshes:
        for soup in mesh_soups_of(mesh):
            whole = trimesh.Trimesh(soup.triangles.reshape(-1, 3), np.arange(3 * len(soup)).reshape(-1, 3))
            bodies += [b.triangles for b in whole.split(only_watertight=True)]
    return bodies


_NUDGE = np.array([1.3e-9, 2.9e-9, 0.0])


def inside_meshes(world: World, points) -> np.ndarray:
    """For (n, 3) points, whether each lies inside a closed body of the world's meshes: a ray
    straight up from it crosses that body's surface an odd number of times."""
    points = np.asarray(points, np.float64).reshape(-1, 3)
    out = np.zeros(len(points), bool)
    for tris in _closed_bodies(world.meshes):
        a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
        lo, hi = tris[:, :, :2].min(1), tris[:, :, :2].max(1)
        for k, p in enumerate(points):
            # the ray nudged off the lattice's round numbers: a ray along the edge two triangles
            # share would count both or neither
            p = p + _NUDGE
            near = np.flatnonzero((lo <= p[:2]).all(1) & (hi >= p[:2]).all(1))
            if near.size == 0:
                continue
            # barycentric coordinates of the point's x, y in each nearby triangle seen from above
            v0, v1 = (b - a)[near, :2], (c - a)[near, :2]
            v2 = p[:2] - a[near, :2]
            det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
            ok = np.abs(det) > 1e-15
            det = np.where(ok, det, 1.0)
            u = (v2[:, 0] * v1[:, 1] - v2[:, 1] * v1[:, 0]) / det
            v = (v0[:, 0] * v2[:, 1] - v0[:, 1] * v2[:, 0]) / det
            hit = ok & (u >= 0) & (v >= 0) & (u + v < 1)
            z = a[near, 2] + u * (b - a)[near, 2] + v * (c - a)[near, 2]
            out[k] ^= bool(np.count_nonzero(hit & (z > p[2])) % 2)
    return out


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
