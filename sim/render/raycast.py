"""Panoramas of mesh worlds computed without OpenGL, by casting a ray through every pixel: an
independent check of the rendered ones (meshes, an outdoor ground plane and the sky only)."""

from __future__ import annotations

import numba
import numpy as np

from worlds.mjcf import sky_colour
from worlds.model import mesh_soups
from worlds.spec import World


@numba.njit(cache=True, parallel=True)
def _nearest_hits(origin, directions, v0, e1, e2):  # pragma: no cover - compiled
    """For each ray, the index of the nearest triangle it crosses (-1: none) and the distance
    (Moller-Trumbore, both windings)."""
    n = directions.shape[0]
    index = np.full(n, -1, np.int64)
    distance = np.full(n, np.inf)
    for k in numba.prange(n):
        d = directions[k]
        for t in range(v0.shape[0]):
            px = d[1] * e2[t, 2] - d[2] * e2[t, 1]
            py = d[2] * e2[t, 0] - d[0] * e2[t, 2]
            pz = d[0] * e2[t, 1] - d[1] * e2[t, 0]
            det = e1[t, 0] * px + e1[t, 1] * py + e1[t, 2] * pz
            if abs(det) < 1e-14:
                continue
            inv = 1.0 / det
            sx, sy, sz = origin[0] - v0[t, 0], origin[1] - v0[t, 1], origin[2] - v0[t, 2]
            u = (sx * px + sy * py + sz * pz) * inv
            if u < 0.0 or u > 1.0:
                continue
            qx = sy * e1[t, 2] - sz * e1[t, 1]
            qy = sz * e1[t, 0] - sx * e1[t, 2]
            qz = sx * e1[t, 1] - sy * e1[t, 0]
            v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv
            if v < 0.0 or u + v > 1.0:
                continue
            h = (e2[t, 0] * qx + e2[t, 1] * qy + e2[t, 2] * qz) * inv
            if 0.0 < h < distance[k]:
                distance[k], index[k] = h, t
    return index, distance


def raycast_panorama(
    world: World, x: float, y: float, heading_deg: float, *, width: int, height: int, elevation_deg=(-45.0, 45.0)
) -> np.ndarray:
    """The (height, width) uint8 panorama at (x, y) and the camera height, laid out as
    ``PanoramaCamera``'s (column 0 along the heading, azimuth clockwise, rows from the top of the
    band): each pixel the colour of the nearest mesh triangle, the ground (an outdoor space's
    floor at z = 0 over the space and its apron) or the sky, made gray as the world's camera
    makes it. Furniture and walls are not drawn: it is for mesh worlds."""
    lo, hi = elevation_deg
    az = np.radians(heading_deg + np.arange(width) * 360.0 / width)[None, :]
    el = np.radians(hi - (np.arange(height) + 0.5) * (hi - lo) / height)[:, None]
    directions = np.stack(
        [np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el) * np.ones_like(az)], axis=-1
    ).reshape(-1, 3)
    origin = np.array([x, y, world.camera_height], np.float64)
    tris = np.concatenate([s.triangles for _, soups in mesh_soups(world) for s in soups])
    colours = np.concatenate([s.colours for _, soups in mesh_soups(world) for s in soups])
    index, distance = _nearest_hits(origin, directions, tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    rgb = sky_colour(world, np.degrees(np.broadcast_to(el, (height, width)).reshape(-1))).copy()
    rgb[index >= 0] = colours[index[index >= 0]]
    down = directions[:, 2] < 0
    ground_t = np.where(down, -origin[2] / np.where(down, directions[:, 2], -1.0), np.inf)
    gx, gy = origin[0] + ground_t * directions[:, 0], origin[1] + ground_t * directions[:, 1]
    for space in world.spaces:
        if space.outdoor:
            a = space.apron
            on = (
                down
                & (gx >= space.min[0] - a)
                & (gx <= space.max[0] + a)
                & (gy >= space.min[1] - a)
                & (gy <= space.max[1] + a)
                & (ground_t < distance)
            )
            rgb[on] = world.material(space.floor_material).color
    rgb8 = np.round(np.clip(rgb, 0, 1) * 255)
    if world.gray == "green":
        gray = rgb8[:, 1]
    else:
        gray = np.round(rgb8 @ np.array([0.299, 0.587, 0.114]))
    return gray.reshape(height, width).astype(np.uint8)
