"""A world's geometry: the shell of every space (floor, walls cut by openings, ceiling) and the
parts of every object, clutter included, as one list of primitive parts; and its meshes'
triangles in world coordinates."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from worlds.clutter import clutter_objects
from worlds.dressing import surface_parts, wall_objects
from worlds.furniture import object_parts
from worlds.meshfile import (
    MAX_COORDINATE_M,
    MAX_MESH_TRIANGLES,
    MAX_WORLD_TRIANGLES,
    MeshFileError,
    Soup,
    bob_triangles,
    format_of,
    read_mesh,
    transform_soups,
)
from worlds.parts import Part
from worlds.spec import Mesh, Object, Space, World

FLOOR_THICKNESS = 0.05


def all_objects(world: World) -> list[Object]:
    """The spec's objects, the clutter its level and seed produce, then the wall items of its
    dressing (which keep clear of everything before them)."""
    objects = list(world.objects) + clutter_objects(world)
    return objects + wall_objects(world, objects)


def space_of(world: World, x: float, y: float) -> Space | None:
    for space in world.spaces:
        if space.contains(x, y):
            return space
    return None


def _wall_parts(space: Space, side: str) -> list[Part]:
    t, h = space.wall_thickness, space.height
    (x0, y0), (x1, y1) = space.min, space.max
    length = space.wall_length(side)
    cuts = sorted((o.start, o.start + o.width, o.bottom, o.top) for o in space.openings if o.wall == side)
    pieces = []  # (u0, u1, z0, z1) along the wall
    u = -t
    for a, b, bottom, top in cuts:
        if a > u:
            pieces.append((u, a, 0.0, h))
        if top < h:
            pieces.append((a, b, top, h))
        if bottom > 0:
            pieces.append((a, b, 0.0, bottom))
        u = max(u, b)
    if u < length + t:
        pieces.append((u, length + t, 0.0, h))
    parts = []
    for k, (u0, u1, z0, z1) in enumerate(pieces):
        if side in ("north", "south"):
            cy = y1 + t / 2 if side == "north" else y0 - t / 2
            centre, size = (x0 + (u0 + u1) / 2, cy, (z0 + z1) / 2), (u1 - u0, t, z1 - z0)
        else:
            cx = x1 + t / 2 if side == "east" else x0 - t / 2
            centre, size = (cx, y0 + (u0 + u1) / 2, (z0 + z1) / 2), (t, u1 - u0, z1 - z0)
        parts.append(
            Part(
                name=f"{space.name}/wall_{side}_{k}",
                shape="box",
                center=tuple(round(v, 6) for v in centre),
                size=tuple(round(v, 6) for v in size),
                material=space.wall_material,
            )
        )
    return parts


def shell_parts(space: Space) -> list[Part]:
    (x0, y0), (x1, y1) = space.min, space.max
    grow = space.apron if space.outdoor else space.wall_thickness
    floor = Part(
        name=f"{space.name}/floor",
        shape="box",
        center=((x0 + x1) / 2, (y0 + y1) / 2, -FLOOR_THICKNESS / 2),
        size=(x1 - x0 + 2 * grow, y1 - y0 + 2 * grow, FLOOR_THICKNESS),
        material=space.floor_material,
    )
    if space.outdoor:
        return [floor]
    t = space.wall_thickness
    ceiling = Part(
        name=f"{space.name}/ceiling",
        shape="box",
        center=((x0 + x1) / 2, (y0 + y1) / 2, space.height + FLOOR_THICKNESS / 2),
        size=(x1 - x0 + 2 * t, y1 - y0 + 2 * t, FLOOR_THICKNESS),
        material=space.ceiling_material,
    )
    walls = [p for side in space.walls for p in _wall_parts(space, side)]
    return [floor, ceiling, *walls]


def world_parts(world: World) -> list[Part]:
    """Every primitive of the world, in a fixed order (shells, then objects, then clutter and
    wall dressing; each object followed by what its dressing puts on it)."""
    parts = [p for space in world.spaces for p in shell_parts(space)]
    for obj in all_objects(world):
        space = space_of(world, *obj.position)
        ceiling = space.height if space is not None and not space.outdoor else 3.0
        parts.extend(object_parts(obj, material=obj.material, seed=world.seed, ceiling=ceiling))
        parts.extend(surface_parts(world, obj, ceiling=ceiling))
    if world.sun is not None:
        from worlds.daylight import sunlit_parts

        parts.extend(sunlit_parts(world, parts))
    return parts


@functools.lru_cache(maxsize=16)
def mesh_soups_of(mesh: Mesh) -> tuple[Soup, ...]:
    """One mesh entry's soups in world coordinates, coloured; read once per process."""
    soups = transform_soups(
        read_mesh(mesh.path, format=mesh.format), scale=mesh.scale, yaw_deg=mesh.yaw, offset=mesh.offset
    )
    tint = np.asarray(mesh.tint)
    out = []
    for soup in soups:
        far = np.abs(soup.triangles).max(axis=(1, 2)) > MAX_COORDINATE_M
        if far.any():
            k = int(np.argmax(far))
            raise MeshFileError(
                mesh.path,
                f"triangle {k} lies {np.abs(soup.triangles[k]).max():.3g} m from the world's origin, beyond "
                f"{MAX_COORDINATE_M:g} m (worlds.meshfile.MAX_COORDINATE_M); check the mesh's units and offset",
            )
        base = np.broadcast_to(np.asarray(mesh.color), soup.colours.shape) if mesh.color is not None else soup.colours
        out.append(dataclasses.replace(soup, colours=np.ascontiguousarray(base * tint)))
    return tuple(out)


def mesh_soups(world: World) -> list[tuple[Mesh, tuple[Soup, ...]]]:
    """Each of the world's meshes with its triangles in world coordinates and their colours
    (the file's or the entry's, times its tint); read once per process. Their triangles
    together are at most ``MAX_WORLD_TRIANGLES``, counted as they are read (a BoB file's from
    its size before), so a world of many large meshes is refused before it fills the memory."""
    out, total = [], 0
    for mesh in world.meshes:
        ahead = bob_triangles(mesh.path) if format_of(mesh.path, mesh.format) == "bob" else None
        if ahead is not None and ahead <= MAX_MESH_TRIANGLES:  # above it, read_mesh says so of the file
            _world_within_limit(world, mesh, total + ahead)
        soups = mesh_soups_of(mesh)
        total += sum(len(s) for s in soups)
        _world_within_limit(world, mesh, total)
        out.append((mesh, soups))
    return out


def _world_within_limit(world: World, mesh: Mesh, total: int) -> None:
    if total > MAX_WORLD_TRIANGLES:
        raise MeshFileError(
            mesh.path,
            f"brings {world.name}'s meshes to {total:,} triangles, above the limit of {MAX_WORLD_TRIANGLES:,} "
            "for a world's meshes together (worlds.meshfile.MAX_WORLD_TRIANGLES)",
        )
