"""Parts as triangles, tessellated exactly as MuJoCo's classic renderer draws its built-in box
and cylinder, so that a merged mesh is lit (per vertex) and textured like the primitives.

MuJoCo lights per vertex (fixed-function Gouraud shading), so a wall's shading depends on where
its vertices are: a box face is a grid of ``numquads`` x ``numquads`` quads, a cylinder has
``numslices`` x ``numstacks`` side quads and end disks of ``numstacks // 2`` rings. Texture
coordinates follow the same source (``render_context.c``, ``makeBuiltin``), scaled as
``settexture`` scales them for a ``texuniform`` material: by ``texrepeat`` times the geom's
first two half-sizes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from worlds.parts import Part

# MuJoCo's <quality> defaults, written into every MJCF so both forms use the same tessellation.
NUMQUADS = 4
NUMSLICES = 28
NUMSTACKS = 16
# A small cylinder's outline may fall this far (metres) inside its circle: a tenth of a pixel
# at 0.5 m from the default camera (0.7 degrees a pixel).
SAG_M = 0.0006
MIN_SLICES = 8


@dataclasses.dataclass(frozen=True)
class Triangles:
    """Triangle soup: ``vertices`` and ``normals`` (n, 3, 3) and ``uv`` (n, 3, 2), float64."""

    vertices: np.ndarray
    normals: np.ndarray
    uv: np.ndarray

    def __len__(self) -> int:
        return len(self.vertices)

    @staticmethod
    def concatenate(items: list["Triangles"]) -> "Triangles":
        return Triangles(*(np.concatenate([getattr(t, f) for t in items]) for f in ("vertices", "normals", "uv")))


def part_rotation(part: Part) -> np.ndarray:
    """The part frame's rotation into the world (a compass yaw is a clockwise turn about z;
    x-axis cylinders are first laid down, their z axis turned onto x)."""
    f = math.radians(part.yaw)
    c, s = math.cos(f), math.sin(f)
    yaw = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    if part.shape == "cylinder" and part.axis == "x":
        return yaw @ np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    return yaw


def _quads(v: np.ndarray, n: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Quads (q, 4, ...) split into triangles as Mesa splits GL_QUADS: (0, 1, 3) and (1, 2, 3)
    (Gouraud shading interpolates along the diagonal, so the split shows in the pixels)."""
    order = np.array([[0, 1, 3], [1, 2, 3]])
    return tuple(a[:, order].reshape(-1, 3, a.shape[-1]) for a in (v, n, t))


def _box_local(steps: tuple[int, int, int]) -> tuple[np.ndarray, ...]:
    """The unit box (-1..1) with each face a grid of quads, ``steps[d]`` along local axis d;
    texture coordinates run 0..1 across each face as in MuJoCo's box."""
    verts, norms, uvs = [], [], []
    # (normal, the two local axes the face spans, corner order, bottom-face texture layout)
    faces = [
        ((0, 0, 1), (0, 1), False),
        ((0, 0, -1), (0, 1), True),
        ((1, 0, 0), (1, 2), False),
        ((-1, 0, 0), (1, 2), True),
        ((0, -1, 0), (0, 2), False),
        ((0, 1, 0), (0, 2), True),
    ]
    for normal, (i, j), flipped in faces:
        ni, nj = steps[i], steps[j]
        axis = int(np.flatnonzero(normal)[0])
        for x in range(ni):
            for y in range(nj):
                a0, a1 = 2 * x / ni - 1, 2 * (x + 1) / ni - 1
                b0, b1 = 2 * y / nj - 1, 2 * (y + 1) / nj - 1
                u0, u1 = x / ni, (x + 1) / ni
                if flipped:  # bottom, left, back: MuJoCo winds these the other way
                    corners = [(a0, b1), (a1, b1), (a1, b0), (a0, b0)]
                    v0, v1 = 1.0 - (y + 1) / nj, 1.0 - y / nj
                else:
                    corners = [(a0, b0), (a1, b0), (a1, b1), (a0, b1)]
                    v0, v1 = 1.0 - y / nj, 1.0 - (y + 1) / nj
                quad = []
                for a, b in corners:
                    point = [0.0, 0.0, 0.0]
                    point[axis], point[i], point[j] = float(sum(normal)), a, b
                    quad.append(point)
                verts.append(quad)
                norms.append([normal] * 4)
                uvs.append([(u0, v0), (u1, v0), (u1, v1), (u0, v1)])
    return _quads(np.array(verts, float), np.array(norms, float), np.array(uvs, float))


def _cylinder_local(stacks: int, rings: int, slices: int) -> tuple[np.ndarray, ...]:
    """The unit cylinder (radius 1, z -1..1) of ``slices`` sides: ``stacks`` bands of side
    quads, end disks of ``rings`` rings, texture coordinates as MuJoCo's."""
    verts, norms, uvs = [], [], []
    ring = lambda j: 2.0 * math.pi * j / slices  # noqa: E731
    for i in range(stacks):  # the side
        h1, h2 = 2 * i / stacks - 1, 2 * (i + 1) / stacks - 1
        for j in range(slices):
            a1, a2 = ring(j), ring(j + 1)
            quad = [
                (math.cos(a1), math.sin(a1), h1),
                (math.cos(a2), math.sin(a2), h1),
                (math.cos(a2), math.sin(a2), h2),
                (math.cos(a1), math.sin(a1), h2),
            ]
            verts.append(quad)
            norms.append([(x, y, 0.0) for x, y, _ in quad])
            u1, u2 = j / slices, (j + 1) / slices
            uvs.append([(u1, (1 - h1) / 2), (u2, (1 - h1) / 2), (u2, (1 - h2) / 2), (u1, (1 - h2) / 2)])
    side = _quads(np.array(verts), np.array(norms), np.array(uvs))
    disks = [_disk_local(sign, rings, slices) for sign in (-1, 1)]
    return tuple(np.concatenate([d[k] for d in disks] + [side[k]]) for k in range(3))


def _disk_local(sign: int, stacks: int, slices: int) -> tuple[np.ndarray, ...]:
    def point(a, r):
        return (r * math.cos(a), r * math.sin(a), float(sign))

    def uv(p):
        return (0.5 + 0.5 * p[0], 0.5 + 0.5 * p[1])

    tris, quads = [], []
    r1 = 1.0 / stacks
    for j in range(slices):
        a1, a2 = 2 * math.pi * j / slices, 2 * math.pi * (j + 1) / slices
        v1, v2, v3 = point(a1, r1), point(a2, r1), (0.0, 0.0, float(sign))
        tris.append([v1, v2, v3] if sign > 0 else [v3, v2, v1])
    for i in range(stacks - 1):
        ra, rb = (i + 1) / stacks, (i + 2) / stacks
        for j in range(slices):
            a1, a2 = 2 * math.pi * j / slices, 2 * math.pi * (j + 1) / slices
            q = [point(a1, rb), point(a2, rb), point(a2, ra), point(a1, ra)]
            quads.append(q if sign > 0 else q[::-1])
    normal = (0.0, 0.0, float(sign))
    t_v = np.array(tris)
    t_n = np.tile(normal, (len(tris), 3, 1))
    t_t = np.array([[uv(p) for p in t] for t in tris])
    if not quads:
        return t_v, t_n, t_t
    q_v, q_n, q_t = _quads(
        np.array(quads), np.tile(normal, (len(quads), 4, 1)), np.array([[uv(p) for p in q] for q in quads])
    )
    return np.concatenate([t_v, q_v]), np.concatenate([t_n, q_n]), np.concatenate([t_t, q_t])


_LOCAL: dict[tuple, tuple[np.ndarray, ...]] = {}


def slices_within_sag(radius: float) -> int:
    """The fewest sides (at least ``MIN_SLICES``, at most ``NUMSLICES``) of a polygon whose
    edges lie within ``SAG_M`` of a circle of ``radius`` metres."""
    if radius <= SAG_M:
        return MIN_SLICES
    return int(min(NUMSLICES, max(MIN_SLICES, math.ceil(math.pi / math.acos(1.0 - SAG_M / radius)))))


def _local(shape: str, steps: tuple[int, ...]) -> tuple[np.ndarray, ...]:
    key = (shape, steps)
    if key not in _LOCAL:
        _LOCAL[key] = _box_local(steps) if shape == "box" else _cylinder_local(*steps)
    return _LOCAL[key]


def half_sizes(part: Part) -> tuple[float, float, float]:
    """The part's size as MuJoCo's scene holds it: box half extents; cylinder (r, r, half length)."""
    if part.shape == "box":
        return (part.size[0] / 2, part.size[1] / 2, part.size[2] / 2)
    return (part.size[0] / 2, part.size[0] / 2, part.size[2] / 2)


def part_triangles(part: Part, *, texrepeat: float = 0.0, coarse_below: float = 0.0) -> Triangles:
    """The part's triangles in the world; ``texrepeat`` > 0 scales texture coordinates as a
    ``texuniform`` material with that repeat does (0 leaves them unscaled). Along a box edge
    no longer than ``coarse_below`` metres its faces have one quad instead of MuJoCo's
    ``NUMQUADS``: across so short a span the per-vertex lighting barely changes, and the
    vertices along longer edges stay where MuJoCo puts them. Likewise a cylinder no longer
    than that has one band of side quads, and one no wider has end disks of one ring and only
    as many sides as keep its outline within ``SAG_M`` of the circle (MuJoCo's ``NUMSLICES``
    at most): a bottle 3 cm across needs 12, not 28."""
    if part.shape == "box":
        steps = tuple(1 if extent <= coarse_below else NUMQUADS for extent in part.size)
    else:
        steps = (
            1 if part.size[2] <= coarse_below else NUMSTACKS,
            1 if part.size[0] <= coarse_below else NUMSTACKS // 2,
            slices_within_sag(part.size[0] / 2) if part.size[0] <= coarse_below else NUMSLICES,
        )
    v, n, t = _local(part.shape, steps)
    size = np.array(half_sizes(part))
    rot = part_rotation(part)
    vertices = (v * size) @ rot.T + np.asarray(part.center)
    normals = n / size
    normals = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    normals = normals @ rot.T
    uv = t * (texrepeat * size[:2]) if texrepeat > 0 else t
    return Triangles(vertices, normals, uv)
